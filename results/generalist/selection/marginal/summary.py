"""The table of ../marginal.md from the validation files in this folder: per run, the heavy set's
mean normalized censored TCT, its paired difference to lookahead (t 95% over the 16 scenarios),
episodes finished, EC, and the 40 fresh scenarios' three set means and their mean weighted by
scenarios. Lookahead and the shipped seeds come from ../backlog/heavy_shipped.csv. With
``--compare A1,A2,.. B1,B2,..`` it compares two cells of runs instead (../rivals_seeds.md): per set,
each cell's mean over its runs, their difference with a paired t 95% interval over the scenarios
(each scenario's mean over a cell's runs), and a Welch test on the runs' set means; the fresh
scenarios also split by whether the fleet has heavy carriers.

    python results/generalist/selection/marginal/summary.py shipped_s0 td0_s0 mr_s0 ...
    python results/generalist/selection/marginal/summary.py --compare rivals_long_s0,rivals_long_s1 shipped_s0,shipped_s1

``--set fresh96`` (first, before the rest) reads another decision set of validate_checkpoints.py's
DECISION_SETS instead of the fresh 40 (``fresh40``). A label ``METHOD@LABEL`` reads METHOD's episodes
from LABEL's files (a classical method played beside a checkpoint, e.g. ``lookahead@shipped_s0``);
a plain label reads the checkpoint's (``#0 iql``).
"""
import csv
import sys
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[3] / "benchmarks"))
from validate_checkpoints import DECISION_SETS  # noqa: E402

SHIPPED = HERE.parent / "backlog" / "heavy_shipped.csv"
SETS: dict[int, int] = {}  # the decision set read: its sets' seeds -> scenarios (use_set)


def use_set(name: str) -> None:
    """Read the decision set ``name`` of DECISION_SETS from now on."""
    if name not in DECISION_SETS:
        raise SystemExit(f"--set: one of {', '.join(sorted(DECISION_SETS))}, got {name!r}")
    SETS.clear()
    SETS.update({s.seed: s.scenarios for s in DECISION_SETS[name]})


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


def fresh_sets(label: str) -> dict[int, list[dict]]:
    """The label's episodes in each set of the decision set it was scored on, by set seed."""
    method, _, label = label.rpartition("@")
    paths = {seed: HERE / f"fresh_{label}_{seed}.csv" for seed in SETS}
    return {seed: rows(path, method or "#0 iql") for seed, path in paths.items() if path.exists()}


def fresh_rows(label: str) -> list[dict]:
    """The label's episodes on the decision set's scenarios (scenario names made unique per set)."""
    return [{**r, "scenario": f"{seed}/{r['scenario']}"} for seed, rs in fresh_sets(label).items() for r in rs]


def fresh_fleet_rows(heavy: bool):
    """A loader of the label's fresh episodes on the scenarios whose fleet has heavy carriers
    (``heavy``) or has none."""
    return lambda label: [r for r in fresh_rows(label) if (int(r["n_heavy"]) > 0) == heavy]


def weighted(per: dict[str, float]) -> float:
    """Mean over scenarios (the fresh sets weighted by their scenario counts, as in the table)."""
    return float(np.mean(list(per.values())))


def cell_text(scores: list[float]) -> str:
    return f"{np.mean(scores):.3f} ({', '.join(f'{x:.3f}' for x in scores)})"


def compare(cell_a: list[str], cell_b: list[str]) -> None:
    print("| set | A (runs) | B (runs) | A − B [paired t 95% over scenarios] | Welch p over runs |")
    print("|---|---|---|---|---|")
    fresh = f"fresh {sum(SETS.values())}"
    for name, load in (("heavy", heavy_rows), (fresh, fresh_rows), (f"{fresh}: heavy fleets", fresh_fleet_rows(True)),
                       (f"{fresh}: other fleets", fresh_fleet_rows(False))):
        per_a = [per_scenario(load(label)) for label in cell_a]
        per_b = [per_scenario(load(label)) for label in cell_b]
        if not all(per_a + per_b):
            print(f"| {name} | not scored for every run | | | |")
            continue
        scen = sorted(per_a[0])
        if any(sorted(p) != scen for p in per_a + per_b):
            raise SystemExit(f"{name}: the runs were not scored on the same scenarios")
        d = np.array([np.mean([p[s] for p in per_a]) - np.mean([p[s] for p in per_b]) for s in scen])
        half = stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
        runs_a, runs_b = [weighted(p) for p in per_a], [weighted(p) for p in per_b]
        p_value = stats.ttest_ind(runs_a, runs_b, equal_var=False).pvalue if min(len(runs_a), len(runs_b)) > 1 else float("nan")
        name = name if load in (heavy_rows, fresh_rows) else f"{name} ({len(scen)})"
        print(f"| {name} | {cell_text(runs_a)} | {cell_text(runs_b)} | {d.mean():+.3f} ± {half:.3f} | {p_value:.2f} |")


def main(labels: list[str]) -> None:
    look = per_scenario(rows(SHIPPED, "lookahead"))
    print("| run | heavy | − lookahead [t 95%] | finished | EC (kJ) | " + " | ".join(f"fresh {s}" for s in SETS)
          + " | fresh weighted |")
    print("|---" * (6 + len(SETS)) + "|")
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
        means = {seed: np.mean([float(r["tct_censored_normalized"]) for r in rs]) for seed, rs in fresh_sets(label).items()}
        cells += [f"{means[s]:.3f}" if s in means else "" for s in SETS]
        full = len(means) == len(SETS)
        cells.append(f"{sum(SETS[s] * means[s] for s in SETS) / sum(SETS.values()):.3f}" if full else "")
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    args = sys.argv[1:]
    name, args = (args[1], args[2:]) if args[:1] == ["--set"] else ("fresh40", args)
    use_set(name)
    if args[:1] == ["--compare"]:
        compare(args[1].split(","), args[2].split(","))
    else:
        main(args)
