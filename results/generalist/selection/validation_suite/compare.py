"""Two cells of runs on the validation suite, paired per scenario: the decision of a screen.

A cell is comma-separated labels of runs/LABEL (each played by play.sh); ``METHOD@LABEL`` takes
another player of that folder (a classical method, e.g. ``lookahead@classical``), a plain label
its learned player. Scores are each scenario's mean normalized censored TCT over episodes, a cell's
the mean over its runs; only the scenarios every run played count. Prints the cells' means, the
paired difference A - B with its t 95% interval over the scenarios, and each scenario's difference:

    python results/generalist/selection/validation_suite/compare.py sel_s0,sel_s1,sel_s2 shipped_s0,shipped_s1,shipped_s2
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from analyse import HERE, paired, suite_scores


def run_scores(label: str) -> dict[str, float]:
    """One run's per-scenario scores: ``METHOD@LABEL`` or ``LABEL`` (its learned player)."""
    method, _, folder = label.rpartition("@")
    if not method:
        method = json.loads((HERE / "runs" / folder / "suite.json").read_text())["aggregate"][0]["method"]
    return suite_scores(HERE / "runs" / folder, method)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a", help="comma-separated labels of cell A")
    parser.add_argument("b", help="comma-separated labels of cell B")
    args = parser.parse_args()
    cells = [[run_scores(x) for x in cell.split(",")] for cell in (args.a, args.b)]
    common = set.intersection(*(set(r) for cell in cells for r in cell))
    cells = [[{s: r[s] for s in common} for r in cell] for cell in cells]
    means = [[float(np.mean(list(r.values()))) for r in cell] for cell in cells]
    for name, cell, m in zip((args.a, args.b), cells, means):
        print(f"{name}: {np.mean(m):.3f} ({', '.join(f'{x:.3f}' for x in m)}) over {len(common)} scenarios")
    print(f"A - B: {paired(*cells)} (paired t 95% over the scenarios)\n")
    print("| scenario | A | B | A - B |")
    print("|---|---|---|---|")
    for s in sorted(common):
        a, b = (float(np.mean([r[s] for r in cell])) for cell in cells)
        print(f"| {s} | {a:.3f} | {b:.3f} | {a - b:+.3f} |")


if __name__ == "__main__":
    main()
