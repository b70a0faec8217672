"""Medians and ratios of a side-by-side run (``benchmarks/side_by_side.sh``): the three timed runs
of each tree (warm-up ``-0`` left out), for the fields the comparison keeps.

    python benchmarks/side_by_side_summary.py outputs/side_by_side

Training: ``frames_per_s``. Env: site steps/s at B=64 (``env_steps_per_s * batch`` of the
``torchrl B=64`` row, the fields both trees write), its ``choices_per_s`` where written, and the
PettingZoo row's ``env_steps_per_s``.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

TIMED = (1, 2, 3)


def _runs(folder: Path, bench: str, tree: str) -> list[dict[str, float]]:
    out = []
    for i in TIMED:
        data = json.loads((folder / f"{bench}-{tree}-{i}.json").read_text())
        if bench == "train":
            out.append({"frames_per_s": data["frames_per_s"]})
            continue
        rows = {row["api"]: row for row in data["rows"]}
        b64 = rows["torchrl B=64"]
        out.append({
            "site_steps_per_s": round(b64["env_steps_per_s"] * b64["batch"], 1),
            "choices_per_s": b64.get("choices_per_s", float("nan")),
            "pettingzoo_env_steps_per_s": rows["pettingzoo"]["env_steps_per_s"],
        })
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    folder = parser.parse_args().folder
    for bench in ("train", "env"):
        old, new = _runs(folder, bench, "old"), _runs(folder, bench, "new")
        for field in old[0]:
            a = statistics.median(r[field] for r in old)
            b = statistics.median(r[field] for r in new)
            runs = lambda rs: ", ".join(f"{r[field]:.0f}" for r in rs)  # noqa: E731
            print(f"{bench:5s} {field:28s} old {a:8.1f} ({runs(old)})  new {b:8.1f} ({runs(new)})  ratio {b / a:.3f}")


if __name__ == "__main__":
    main()
