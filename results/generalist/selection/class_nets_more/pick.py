"""Pick B of class_nets_more/rule.txt: of a run's kept policies at or after FIRST frames (the first
evaluation after the demonstrations end), the one with the lowest training-time validation score
(ties: the earlier); copies it to OUT (a new file) and prints the pick.

    python results/generalist/selection/class_nets_more/pick.py RUN OUT
"""
import csv
import shutil
import sys
from pathlib import Path

from arl.train import evaluated_checkpoint

FIRST = 230_400


def pick(run: Path) -> tuple[int, float]:
    """(frames, score) of the pick among the run's evaluations logged at or after FIRST frames."""
    with open(run / "logs" / "scalars" / "eval" / "tct_censored_normalized.csv") as fh:
        scores = [(int(frames), float(score)) for frames, score in csv.reader(fh)]
    after = [(score, frames) for frames, score in scores if frames >= FIRST]
    if not after:
        raise SystemExit(f"{run}: no evaluation at or after {FIRST} frames")
    score, frames = min(after)
    return frames, score


def main(run: Path, out: Path) -> None:
    frames, score = pick(run)
    with open(evaluated_checkpoint(run, frames), "rb") as fh, open(out, "xb") as dst:
        shutil.copyfileobj(fh, dst)
    print(f"{run}: pick B at {frames} frames (training-time validation {score:.4f}) -> {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
