"""The validation-suite check of rule.txt: how well each decision set (the validation suite, fresh96)
ranks the policies as the test split does, and how it decides the past screens.

Reads the policies from queue.txt (label, algorithm, checkpoint: the test split's folders lie beside
the checkpoint's folder), the validation suite's runs from runs/LABEL, fresh96's episodes from
../marginal/fresh_LABEL_60000.csv and the test split from eval-allocation and eval-unseen (the
classical methods from the shipped seed 0's). Prints markdown:

    python results/generalist/selection/validation_suite/analyse.py > results/generalist/selection/validation_suite/analysis.md
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy import stats

from arl.suite import CLASSICAL
from arl.table1 import read_benchmark_folder
from arl.train import read_checkpoint

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
MARGINAL = HERE.parent / "marginal"
SHIPPED_TEST = ROOT / "results/generalist/iql_slots"
TEST_SUITES = ("allocation", "unseen")
PREFIX = {"allocation": "a", "unseen": "u"}  # the validation twin of test scenario S of a split is PREFIX_S
SCREENS = {"rivals": "rivals_s", "demo_200k": "demo_200k_s", "class_nets_more": "cnm_s"}
SHIPPED = ["shipped_s0", "shipped_s1", "shipped_s2"]


class Policy(NamedTuple):
    label: str
    algo: str
    run: Path  # the run's results folder (checkpoints/, eval-*/)
    encoder: str  # the checkpoint's algo.encoder


def policies() -> list[Policy]:
    """The policies of queue.txt (its lines with a checkpoint)."""
    out = []
    for line in (HERE / "queue.txt").read_text().split("\n"):
        parts = line.split()
        if len(parts) == 3:
            meta = read_checkpoint(ROOT / parts[2])["meta"]
            out.append(Policy(parts[0], parts[1], (ROOT / parts[2]).parent.parent, meta["algo_cfg"].get("encoder", "mlp")))
    return out


def mean(scores: dict[str, float]) -> float:
    """The mean over scenarios."""
    return float(np.mean(list(scores.values())))


def suite_scores(folder: Path, method: str) -> dict[str, float]:
    """Per scenario, the mean normalized censored TCT of ``method`` in a suite's output folder."""
    data = read_benchmark_folder(folder)[method]
    return {s: float(np.mean(v["tct_norm"])) for s, v in data.items()}


def test_scores(run: Path, method: str) -> dict[str, float]:
    """Per test scenario (named as its validation twin), over both splits."""
    return {f"{PREFIX[split]}_{s}": v for split in TEST_SUITES for s, v in suite_scores(run / f"eval-{split}", method).items()}


def fresh96_scores(label: str, algo: str) -> dict[str, float] | None:
    """Per fresh96 scenario, the mean over its episodes of the run's player; None if not played."""
    path = MARGINAL / f"fresh_{label}_60000.csv"
    if not path.exists():
        return None
    per: dict[str, list[float]] = {}
    with path.open() as f:
        for row in csv.DictReader(f):
            if row["method"] == f"#0 {algo}":
                per.setdefault(row["scenario"], []).append(float(row["tct_censored_normalized"]))
    return {s: float(np.mean(v)) for s, v in per.items()}


def paired(a: list[dict[str, float]], b: list[dict[str, float]]) -> str:
    """Mean over scenarios of (mean of a's runs − mean of b's runs) with its paired t 95% half-width."""
    scen = sorted(a[0])
    d = np.array([np.mean([x[s] for x in a]) - np.mean([x[s] for x in b]) for s in scen])
    half = stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
    return f"{d.mean():+.3f} ± {half:.3f}"


def correlations(x: list[float], y: list[float]) -> str:
    """Pearson, Spearman and Kendall correlation of two paired lists."""
    return (f"Pearson {stats.pearsonr(x, y)[0]:+.2f}, Spearman {stats.spearmanr(x, y)[0]:+.2f}, "
            f"Kendall {stats.kendalltau(x, y)[0]:+.2f}")


def main() -> None:
    """Prints the check's four parts (rule.txt) as markdown."""
    pols = policies()
    val = {p.label: suite_scores(HERE / "runs" / p.label, p.algo) for p in pols}
    test = {p.label: test_scores(p.run, p.algo) for p in pols}
    f96 = {p.label: fresh96_scores(p.label, p.algo) for p in pols}
    common = set.intersection(*(set(v) for v in list(val.values()) + list(test.values())))
    left_out = sorted(set.union(*(set(v) for v in val.values())) - common)
    val = {x: {s: v for s, v in d.items() if s in common} for x, d in val.items()}
    test = {x: {s: v for s, v in d.items() if s in common} for x, d in test.items()}
    print(f"Scenarios every policy played: {len(common)} of each split's twins and test scenarios "
          f"(left out: {', '.join(left_out) or 'none'}: one network per robot cannot play 20 robots).\n")
    print("## Per policy (mean normalized censored TCT over the scenarios)\n")
    print(f"| policy | validation suite ({len(common)}) | fresh96 (96) | test allocation | test unseen | test ({len(common)}) |")
    print("|---|---|---|---|---|---|")
    for p in pols:
        t = test[p.label]
        parts = [np.mean([v for s, v in t.items() if s.startswith(PREFIX[split] + "_")]) for split in TEST_SUITES]
        fresh = f"{mean(f96[p.label]):.3f}" if f96[p.label] else "not played"
        print(f"| {p.label} | {mean(val[p.label]):.3f} | {fresh} | {parts[0]:.3f} | {parts[1]:.3f} | {mean(t):.3f} |")
    print("\n## Agreement with the test split's ranking\n")
    iql = [p for p in pols if p.algo == "iql"]
    for name, group in (("all policies", pols), ("iql (one network per robot)", iql),
                        ("iql with the slot encoder", [p for p in iql if p.encoder == "slots"])):
        labels = [p.label for p in group]
        t = [mean(test[x]) for x in labels]
        print(f"- {name} ({len(labels)}): validation suite {correlations([mean(val[x]) for x in labels], t)}")
        print(f"  - fresh96: {correlations([mean(f96[x]) for x in labels], t)}")
    print("\n## The past screens: three seeds against shipped seeds 0-2, paired per scenario [t 95%]\n")
    print("| screen | validation suite | fresh96 | test split |")
    print("|---|---|---|---|")
    for screen, prefix in SCREENS.items():
        cand = sorted(x for x in val if x.startswith(prefix))
        fresh = (paired([f96[x] for x in cand], [f96[x] for x in SHIPPED])
                 if all(f96[x] for x in cand + SHIPPED) else "not played")
        print(f"| {screen} | {paired([val[x] for x in cand], [val[x] for x in SHIPPED])} | {fresh} | "
              f"{paired([test[x] for x in cand], [test[x] for x in SHIPPED])} |")
    print("\n## Per scenario: the shipped seeds against the best classical method, twin beside test\n")
    classical_val = read_benchmark_folder(HERE / "runs" / "classical")
    fixed = (*CLASSICAL, "ptq")
    classical_test = {m: {} for m in fixed}
    for split in TEST_SUITES:
        for m, per in read_benchmark_folder(SHIPPED_TEST / f"eval-{split}").items():
            if m in fixed:
                classical_test[m].update({f"{PREFIX[split]}_{s}": float(np.mean(v["tct_norm"])) for s, v in per.items()})
    classical_val = {m: {s: float(np.mean(v["tct_norm"])) for s, v in per.items()} for m, per in classical_val.items()
                     if m in fixed}
    print("| scenario | validation: best classical | shipped (3 seeds) | gap | test: best classical | shipped | gap |")
    print("|---|---|---|---|---|---|---|")
    gaps_v, gaps_t = [], []
    for s in sorted(common):
        cells = [s]
        for scores, classical, gaps in ((val, classical_val, gaps_v), (test, classical_test, gaps_t)):
            best = min(CLASSICAL, key=lambda m: classical[m][s])
            ship = float(np.mean([scores[x][s] for x in SHIPPED]))
            gaps.append(100 * (ship / classical[best][s] - 1))
            cells += [f"{best} {classical[best][s]:.3f}", f"{ship:.3f}", f"{gaps[-1]:+.1f}%"]
        print("| " + " | ".join(cells) + " |")
    print(f"\nPer-scenario gaps of the shipped seeds, twin vs test: {correlations(gaps_v, gaps_t)}.")
    for name, classical, scores in (("validation suite", classical_val, val), ("test split", classical_test, test)):
        means = {m: float(np.mean([v[s] for s in common])) for m, v in classical.items()}
        best = min(CLASSICAL, key=means.get)
        ship = float(np.mean([mean(scores[x]) for x in SHIPPED]))
        print(f"- {name}: best classical {best} {means[best]:.3f}, PTQ {means['ptq']:.3f}, shipped {ship:.3f} "
              f"({100 * (1 - ship / means['ptq']):.1f}% below PTQ)")


if __name__ == "__main__":
    main()
