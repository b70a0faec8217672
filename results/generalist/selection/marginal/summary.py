"""The table of ../marginal.md from the validation files in this folder: per run, the heavy set's
mean normalized censored TCT, its paired difference to lookahead (t 95% over the 16 scenarios),
episodes finished, EC, and the 40 fresh scenarios' three set means and their mean weighted by
scenarios. Lookahead and the shipped seeds come from ../backlog/heavy_shipped.csv.

    python results/generalist/selection/marginal/summary.py shipped_s0 td0_s0 mr_s0 ...
"""
import csv
import sys
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).parent
SHIPPED = HERE.parent / "backlog" / "heavy_shipped.csv"
SETS = {20000: 8, 30000: 16, 40000: 16}  # fresh set seed -> scenarios


def rows(path: Path, method: str = "#0 iql") -> list[dict]:
    return [r for r in csv.DictReader(open(path)) if r["method"] == method]


def per_scenario(rs: list[dict]) -> dict[str, float]:
    out: dict[str, list[float]] = {}
    for r in rs:
        out.setdefault(r["scenario"], []).append(float(r["tct_censored_normalized"]))
    return {s: float(np.mean(v)) for s, v in out.items()}


def heavy_rows(label: str) -> list[dict]:
    if label.startswith("shipped_s"):
        return rows(SHIPPED, f"#{label[-1]} iql")
    path = HERE / f"heavy_{label}.csv"
    return rows(path) if path.exists() else []


def main(labels: list[str]) -> None:
    look = per_scenario(rows(SHIPPED, "lookahead"))
    print("| run | heavy | − lookahead [t 95%] | finished | EC (kJ) | fresh 20000 | 30000 | 40000 | fresh weighted |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label in labels:
        cells = [label]
        rs = heavy_rows(label)
        if rs:
            per = per_scenario(rs)
            d = np.array([per[s] - look[s] for s in sorted(per)])
            half = stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
            tct = np.mean([float(r["tct_censored_normalized"]) for r in rs])
            done = sum(float(r["success"]) for r in rs)
            ec = np.mean([float(r["energy"]) for r in rs]) / 1000
            cells += [f"{tct:.3f}", f"{d.mean():+.3f} ± {half:.3f}", f"{done:.0f} / {len(rs)}", f"{ec:.1f}"]
        else:
            cells += [""] * 4
        means = {}
        for seed in SETS:
            path = HERE / f"fresh_{label}_{seed}.csv"
            if path.exists():
                means[seed] = np.mean([float(r["tct_censored_normalized"]) for r in rows(path)])
        cells += [f"{means[s]:.3f}" if s in means else "" for s in SETS]
        full = len(means) == len(SETS)
        cells.append(f"{sum(SETS[s] * means[s] for s in SETS) / sum(SETS.values()):.3f}" if full else "")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
