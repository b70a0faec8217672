"""Table 1 over training seeds (issue 11 §1): every method on a suite, each learned method from
several training seeds, aggregated with the rliable statistics.

Input: the output folders of ``arl benchmark`` runs (of a suite, or of one scenario) on the same
scenarios, episodes and ``eval.seed``, one per training seed of each learned method (its checkpoint of that seed); the
classical methods are read from the first folder that has them (they do not depend on the
checkpoint). A **run** is one (training seed, evaluation episode): a learned method has
``seeds × episodes`` runs per scenario, a classical one ``episodes``. Over the scenarios every
method played:

- per scenario and method: TCT (censored, s), EC (kJ), SR (%), task success (%) and normalized
  TCT, the mean over episodes; for a learned method the mean over seeds of those and their
  standard deviation across seeds;
- per method: the interquartile mean of normalized censored TCT over runs × scenarios with its
  stratified bootstrap 95% CI (runs resampled within each scenario); the mean and std over seeds
  of the per-seed means; mean EC and SR;
- Welch's t test of every learned method against PTQ and against the best classical method
  (lowest IQM of ``arl.suite.CLASSICAL``), on the runs' scores averaged over scenarios (run
  ``i`` of each scenario is its ``i``-th episode of a seed, so the average removes the scenarios'
  differences and keeps the runs independent).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .evaluation import read_episodes
from .stats import iqm, stratified_bootstrap_ci, welch_test
from .suite import CLASSICAL, read_suite

METRICS = ("tct", "ec", "sr", "task_success", "tct_norm")  # per-episode values read from episodes.csv


@dataclass(frozen=True)
class Runs:
    """One method's per-episode values: ``values[seed][scenario][metric]`` -> (episodes,) array."""

    method: str
    learned: bool
    values: tuple[Mapping[str, Mapping[str, np.ndarray]], ...]

    @property
    def scenarios(self) -> set[str]:
        return set.intersection(*(set(v) for v in self.values))

    def matrix(self, scenarios: Sequence[str], metric: str = "tct_norm") -> np.ndarray:
        """``(runs, scenarios)``: every seed's episodes stacked, one column per scenario."""
        return np.stack([np.concatenate([v[s][metric] for v in self.values]) for s in scenarios], axis=1)

    def per_seed(self, scenarios: Sequence[str], metric: str = "tct_norm") -> np.ndarray:
        """``(seeds, scenarios)``: each seed's mean over episodes."""
        return np.array([[np.nanmean(v[s][metric]) for s in scenarios] for v in self.values])


def read_benchmark_folder(folder: Path) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """``method -> scenario -> metric -> per-episode values`` of one benchmark's folder: a suite's
    (``suite.json`` and a folder per scenario) or a single scenario's (``episodes.csv``)."""
    if (folder / "suite.json").exists():
        results = read_suite(folder)[1]
    elif (folder / "episodes.csv").exists():
        results = {json.loads((folder / "metrics.json").read_text())["scenario"]: read_episodes(folder / "episodes.csv")}
    else:
        raise FileNotFoundError(f"{folder}: no suite.json or episodes.csv (the output folder of arl benchmark)")
    out: dict = {}
    for scenario, evaluations in results.items():
        for e in evaluations:
            col = lambda k: np.array([r[k] for r in e.rows])  # noqa: E731
            out.setdefault(e.method, {})[scenario] = {
                "tct": np.array(e.censored()), "ec": col("energy") / 1000, "sr": 100 * col("success"),
                "task_success": 100 * col("task_success"), "tct_norm": np.array(e.censored_normalized())}
    return out


def learned_label(key: str) -> tuple[str, str]:
    """``(label, method)`` of a key of ``gather``'s ``learned``: ``LABEL=METHOD`` reads ``METHOD``
    from the folders and shows it as ``LABEL`` (two variants of one algorithm side by side), a
    plain ``METHOD`` is its own label."""
    label, _, method = key.rpartition("=")
    return (label or method), method


def gather(learned: Mapping[str, Sequence[Path]]) -> list[Runs]:
    """Every method's runs: each learned method from its folders (one per training seed; keys as in
    :func:`learned_label`), then the classical and other fixed methods from the first folder that
    has them."""
    folders = {key: [read_benchmark_folder(Path(f)) for f in fs] for key, fs in learned.items()}
    labels = {key: learned_label(key) for key in learned}
    out = []
    for key, data in folders.items():
        label, method = labels[key]
        missing = [str(f) for f, d in zip(learned[key], data) if method not in d]
        if missing:
            raise ValueError(f"{method}: not in the suite results of {', '.join(missing)}")
        out.append(Runs(label, True, tuple(d[method] for d in data)))
    played = {method for _, method in labels.values()}
    fixed: dict[str, Runs] = {}
    for data in (d for ds in folders.values() for d in ds):
        for method, values in data.items():
            if method not in played and method not in fixed:
                fixed[method] = Runs(method, False, (values,))
    return out + list(fixed.values())


def common_scenarios(runs: Sequence[Runs]) -> list[str]:
    """The scenarios every method played, in a fixed order."""
    return sorted(set.intersection(*(r.scenarios for r in runs)))


def summarize(runs: Sequence[Runs], reference: str = "ptq") -> list[dict]:
    """Per method: the aggregate of the module docstring over the common scenarios; each learned
    method's row also carries the Welch tests against ``reference`` and the best classical method."""
    scenarios = common_scenarios(runs)
    rows = []
    for r in runs:
        scores = r.matrix(scenarios)
        lo, hi = stratified_bootstrap_ci(scores, iqm)
        seed_means = r.per_seed(scenarios).mean(axis=1)
        rows.append({"method": r.method, "learned": r.learned, "seeds": len(r.values), "runs": scores.shape[0],
                     "iqm": iqm(scores), "ci_low": lo, "ci_high": hi, "mean": float(seed_means.mean()),
                     "std": float(seed_means.std(ddof=1)) if len(seed_means) > 1 else float("nan"),
                     "ec": float(r.per_seed(scenarios, "ec").mean()), "sr": float(r.per_seed(scenarios, "sr").mean()),
                     "run_scores": scores.mean(axis=1)})
    by = {row["method"]: row for row in rows}
    classical = [row for row in rows if row["method"] in CLASSICAL]
    if reference in by and classical:
        best = min(classical, key=lambda row: row["iqm"])["method"]
        for row in (row for row in rows if row["learned"]):
            for other, key in ((reference, "vs_ptq"), (best, "vs_best")):
                t, p = welch_test(row["run_scores"], by[other]["run_scores"])
                row.update({f"{key}_method": other, f"{key}_t": t, f"{key}_p": p,
                            f"{key}_diff": float(row["run_scores"].mean() - by[other]["run_scores"].mean())})
    return rows


def _cell(r: Runs, scenario: str, metric: str, digits: int) -> str:
    means = np.array([np.nanmean(v[scenario][metric]) for v in r.values])
    text = f"{means.mean():.{digits}f}"
    return text + (f" ± {means.std(ddof=1):.{digits}f}" if len(means) > 1 else "")


def scenario_tables(runs: Sequence[Runs]) -> str:
    """Markdown: per scenario (every scenario any method played), the paper's layout."""
    names = sorted(set.union(*(r.scenarios for r in runs)))
    lines = []
    for s in names:
        lines += ["", f"### {s}", "", "| method | seeds | TCT (s) | EC (kJ) | SR (%) | task success (%) | norm. TCT |",
                  "|---|---|---|---|---|---|---|"]
        for r in (r for r in runs if s in r.scenarios):
            cells = [_cell(r, s, m, d) for m, d in (("tct", 1), ("ec", 1), ("sr", 0), ("task_success", 1), ("tct_norm", 3))]
            lines.append(f"| {r.method} | {len(r.values) if r.learned else '—'} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def aggregate_table(rows: Sequence[dict], scenarios: Sequence[str]) -> str:
    """Markdown of :func:`summarize`'s rows and the Welch tests."""
    lines = [f"Aggregate over {len(scenarios)} scenarios ({', '.join(scenarios)}): normalized censored TCT, IQM over "
             "runs (seed × episode) × scenarios with a stratified bootstrap 95% CI; mean ± std over training seeds of "
             "the per-seed means (learned methods).", "",
             "| method | seeds | runs per scenario | IQM [95% CI] | mean ± std over seeds | EC (kJ) | SR (%) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        spread = f"{r['mean']:.3f} ± {r['std']:.3f}" if r["learned"] and r["seeds"] > 1 else f"{r['mean']:.3f}"
        lines.append(f"| {r['method']} | {r['seeds'] if r['learned'] else '—'} | {r['runs']} | {r['iqm']:.3f} "
                     f"[{r['ci_low']:.3f}, {r['ci_high']:.3f}] | {spread} | {r['ec']:.1f} | {r['sr']:.1f} |")
    tested = [r for r in rows if "vs_ptq_t" in r]
    if tested:
        lines += ["", "Welch's t test of each learned method (runs' scores averaged over the scenarios; negative "
                  "difference = faster):", ""]
        for r in tested:
            lines.append(f"- `{r['method']}`: " + "; ".join(
                f"against `{r[key + '_method']}` difference {r[key + '_diff']:+.3f}, t = {r[key + '_t']:+.2f}, "
                f"p = {r[key + '_p']:.2g}" for key in ("vs_ptq", "vs_best")))
    return "\n".join(lines)


def write_table1(out: Path, learned: Mapping[str, Sequence[Path]], title: str) -> str:
    """``table1.md``, ``table1.csv`` (method, seed, scenario, metric means) and ``table1.png`` in
    ``out``; returns the markdown."""
    from .plots import interval_chart

    out.mkdir(parents=True, exist_ok=True)
    runs = gather(learned)
    scenarios = common_scenarios(runs)
    rows = summarize(runs)
    text = f"# {title}\n\n" + aggregate_table(rows, scenarios) + "\n" + scenario_tables(runs) + "\n"
    (out / "table1.md").write_text(text)
    with open(out / "table1.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["method", "seed", "scenario", *METRICS])
        for r in runs:
            for i, values in enumerate(r.values):
                for s, v in values.items():
                    writer.writerow([r.method, i if r.learned else "", s, *(float(np.nanmean(v[m])) for m in METRICS)])
    interval_chart([(r["method"], r["iqm"], r["ci_low"], r["ci_high"]) for r in rows], out / "table1.png",
                   xlabel="normalized censored TCT (IQM, 95% CI)", title=title)
    return text
