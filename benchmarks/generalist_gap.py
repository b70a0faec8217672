"""The gap of a learned method to issue 10's goal, from the output folder of a suite benchmark.

Per scenario: the method's normalized censored TCT, the best classical method's (lowest mean of
``arl.suite.CLASSICAL``) and PTQ's, the gap to the best classical method and the share below PTQ;
then the aggregate's paired bootstrap difference to the best classical method (``suite.json``).
The goal: at or below the best classical method beyond the 95% CI, at least 15% below PTQ on
average, and on no scenario worse than the best classical method by more than 5%.

    python benchmarks/generalist_gap.py results/generalist/iql/eval-allocation [--method iql]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from arl.suite import CLASSICAL


def gap_table(folder: Path, method: str) -> str:
    """Markdown: the per-scenario figures and the aggregate verdict (see the module docstring)."""
    suite = json.loads((folder / "suite.json").read_text())
    lines = [f"`{method}` on suite `{suite['suite']}` ({folder}): normalized censored TCT (mean over episodes).", "",
             "| scenario | " + method + " | best classical | PTQ | vs best classical | below PTQ |", "|---|---|---|---|---|---|"]
    gaps, below = [], []
    for name in suite["leverage"]:
        if name in suite["left_out"]:
            lines.append(f"| {name} | skipped: {suite['left_out'][name]} | | | | |")
            continue
        rows = {m["method"]: m for m in json.loads((folder / name / "metrics.json").read_text())["methods"]}
        value = lambda m: rows[m]["tct_censored_normalized_mean"]  # noqa: E731
        best = min((m for m in rows if m in CLASSICAL), key=value)
        gap, under = value(method) / value(best) - 1, 1 - value(method) / value("ptq")
        gaps.append(gap)
        below.append(under)
        lines.append(f"| {name} | {value(method):.3f} | {value(best):.3f} ({best}) | {value('ptq'):.3f} "
                     f"| {100 * gap:+.1f}% | {100 * under:.1f}% |")
    agg = {r["method"]: r for r in suite["aggregate"]}[method]
    lines += ["", f"Aggregate over {agg['scenarios']} scenarios: {agg['tct_norm_mean']:.3f} "
              f"[{agg['tct_norm_ci_lo']:.3f}, {agg['tct_norm_ci_hi']:.3f}]; minus {agg['vs_best_classical']} "
              f"(the best classical method on the aggregate): {agg['vs_best_mean']:+.3f} "
              f"[{agg['vs_best_ci_lo']:+.3f}, {agg['vs_best_ci_hi']:+.3f}] (paired 95% CI).",
              f"Goal: below the best classical beyond the CI: {'met' if agg['vs_best_ci_hi'] < 0 else 'not met'}; "
              f"on average {100 * np.mean(below):.1f}% below PTQ (goal 15%): {'met' if np.mean(below) >= 0.15 else 'not met'}; "
              f"worst scenario {100 * max(gaps):+.1f}% against the best classical (goal at most +5%): "
              f"{'met' if max(gaps) <= 0.05 else 'not met'}."]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--method", default="iql")
    args = parser.parse_args()
    table = gap_table(args.folder, args.method)
    (args.folder / f"gap_{args.method}.md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
