"""The gap of a learned method to issue 10's goal, from the output folder of a suite benchmark.

Per scenario: the method's normalized censored TCT, the best classical method's (lowest mean of
``arl.suite.CLASSICAL``) and PTQ's, the gap to the best classical method and the share below PTQ;
then the aggregate's paired bootstrap difference to the best classical method
(``arl.suite.aggregate``). The goal: at or below the best classical method beyond the 95% CI, at
least 15% below PTQ on average, and on no scenario worse than the best classical method by more
than 5%. A folder that holds only the learned method (``'algos=[M]'``, a further training seed)
takes the other methods from ``--classical``, a folder of the same suite on the same episode seeds.

    python benchmarks/generalist_gap.py results/generalist/iql/eval-allocation [--method iql]
    python benchmarks/generalist_gap.py results/generalist/vdn/eval-allocation --method vdn \\
        --classical results/generalist/iql_slots/eval-allocation
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from arl.evaluation import Evaluation
from arl.suite import CLASSICAL, aggregate, interval, read_suite

REFERENCE = ("ptq", *CLASSICAL)  # the methods a learned one is measured against


def suite_results(folder: Path, method: str, classical: Path | None = None) -> tuple[dict, dict[str, list[Evaluation]]]:
    """The suite's ``suite.json`` and, per scenario ``method`` played, its evaluation followed by
    PTQ's and the classical methods', from ``folder`` or else from ``classical``, which must hold
    the same episode seeds."""
    suite, played = read_suite(folder)
    reference = classical or folder
    theirs = read_suite(reference)[1] if classical else played
    results = {}
    for name, evaluations in played.items():
        if name in suite["left_out"]:
            continue
        mine = next((e for e in evaluations if e.method == method), None)
        if mine is None:
            raise ValueError(f"{folder / name}: no episodes of {method!r}")
        others = [e for e in theirs.get(name, []) if e.method in REFERENCE]
        seeds = [r["seed"] for r in mine.rows]
        for e in others:
            if [r["seed"] for r in e.rows] != seeds:
                raise ValueError(f"{name}: {e.method} in {reference} played other episode seeds than {method}")
        names = {e.method for e in others}
        if "ptq" not in names or not names & set(CLASSICAL):
            raise ValueError(f"{reference / name}: no ptq or classical method ({', '.join(CLASSICAL)}); "
                             "pass --classical FOLDER, a benchmark of the same suite that ran them")
        results[name] = [mine, *others]
    return suite, results


def gap_table(folder: Path, method: str, classical: Path | None = None) -> str:
    """Markdown: the per-scenario figures and the aggregate verdict (see the module docstring)."""
    suite, results = suite_results(folder, method, classical)
    source = f"{folder}" + (f", the other methods from {classical}" if classical else "")
    lines = [f"`{method}` on suite `{suite['suite']}` ({source}): normalized censored TCT (mean over episodes).", "",
             "| scenario | " + method + " | best classical | PTQ | vs best classical | below PTQ |", "|---|---|---|---|---|---|"]
    gaps, below = [], []
    for name in suite["leverage"]:
        if name in suite["left_out"]:
            lines.append(f"| {name} | skipped: {suite['left_out'][name]} | | | | |")
            continue
        value = {e.method: float(np.mean(e.censored_normalized())) for e in results[name]}
        best = min((m for m in value if m in CLASSICAL), key=value.__getitem__)
        gap, under = value[method] / value[best] - 1, 1 - value[method] / value["ptq"]
        gaps.append(gap)
        below.append(under)
        lines.append(f"| {name} | {value[method]:.3f} | {value[best]:.3f} ({best}) | {value['ptq']:.3f} "
                     f"| {100 * gap:+.1f}% | {100 * under:.1f}% |")
    agg = aggregate(results)[0]
    beyond = ("undetermined (no CI from one episode per scenario)" if np.isnan(agg["vs_best_ci_hi"])
              else "met" if agg["vs_best_ci_hi"] < 0 else "not met")
    lines += ["", f"Aggregate over {agg['scenarios']} scenarios: {agg['tct_norm_mean']:.3f} "
              f"{interval(agg['tct_norm_ci_lo'], agg['tct_norm_ci_hi'])}; minus {agg['vs_best_classical']} "
              f"(the best classical method on the aggregate): {agg['vs_best_mean']:+.3f} "
              f"{interval(agg['vs_best_ci_lo'], agg['vs_best_ci_hi'], '+.3f')} (paired 95% CI).",
              f"Goal: below the best classical beyond the CI: {beyond}; "
              f"on average {100 * np.mean(below):.1f}% below PTQ (goal 15%): {'met' if np.mean(below) >= 0.15 else 'not met'}; "
              f"worst scenario {100 * max(gaps):+.1f}% against the best classical (goal at most +5%): "
              f"{'met' if max(gaps) <= 0.05 else 'not met'}."]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--method", default="iql")
    parser.add_argument("--classical", type=Path, help="the folder to take the other methods from")
    args = parser.parse_args()
    try:
        table = gap_table(args.folder, args.method, args.classical)
    except (ValueError, FileNotFoundError) as err:
        parser.exit(2, f"generalist_gap.py: {err}\n")
    (args.folder / f"gap_{args.method}.md").write_text(table + "\n")
    print(table)


if __name__ == "__main__":
    main()
