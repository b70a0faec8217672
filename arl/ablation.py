"""Ablation studies: train variants of a learner over seeds on one budget and compare them on a
test suite with the rliable statistics (issue 11 §4; the notebooks in ``notebooks/`` call this).

A study (``configs/ablation/NAME.yaml``) names the overrides every run shares (``base``: the
learner, the scenario distribution, the training budget), one list of overrides per variant, the
training seeds, the test suite with its episodes and evaluation seed, the reference variant and the
classical methods shown for context. Each (variant, seed) is an ``arl train`` run in
``OUTPUT/VARIANT/seed_S/`` whose ``best.pt`` ``arl benchmark suite=...`` then plays in
``.../eval/``; the classical methods play the same suite once, in ``OUTPUT/classical/``. A run
whose training finished (its ``trained`` marker), or an evaluation whose ``suite.json`` exists, is
not repeated, so a study interrupted or extended with seeds continues where it stopped; a run
interrupted mid-training is trained again from scratch. ``quick`` (a mapping of the same
keys) replaces them for a smoke run of the same code path. Every statistic is over the scenarios
that every variant and classical method played.

Outputs: ``ablation.csv`` (one row per variant, seed and scenario: normalized censored TCT, EC,
SR), ``ablation.md`` (per variant: the interquartile mean over seeds and scenarios with its
stratified bootstrap 95% CI, the mean and spread of the per-seed means, and a Welch test against the
reference) and ``ablation.png``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from .configs import config_file, shipped
from .envs.config import ConfigError
from .evaluation import write_csv
from .registry import ALGORITHMS
from .stats import holm, iqm, stratified_bootstrap_ci, welch_test
from .suite import read_suite

TRAINED = "trained"  # the marker a run's folder gets once its training finished (an interrupted one is retrained)
SCORE = "tct_censored_normalized_mean"  # the per-scenario score: normalized censored TCT (lower is better)
_FIELDS = ("name", "doc", "base", "variants", "seeds", "suite", "episodes", "eval_seed", "reference", "classical", "quick")


@dataclass(frozen=True)
class Ablation:
    name: str
    doc: str
    base: tuple[str, ...]  # overrides of every training run (algo=..., train.*, ...)
    variants: Mapping[str, tuple[str, ...]]  # variant -> its own overrides
    seeds: tuple[int, ...]  # training seeds
    suite: str  # the test suite every run is evaluated on
    episodes: int  # evaluation episodes per scenario
    eval_seed: int  # the suite's evaluation seed (never a training or selection seed)
    reference: str  # the variant the others are tested against
    classical: tuple[str, ...]  # classical methods evaluated once on the same suite, for context
    quick: Mapping[str, Any]  # replacements of the keys above for a smoke run

    @property
    def algo(self) -> str:
        """The learner every variant trains (the last ``algo=`` of ``base``)."""
        names = [o.split("=", 1)[1] for o in self.base if o.startswith("algo=")]
        return names[-1]

    def quick_mode(self) -> Ablation:
        """This study with its ``quick`` replacements."""
        return ablation_from_dict({**_as_dict(self), **self.quick, "quick": {}}, self.name)


def _as_dict(a: Ablation) -> dict[str, Any]:
    return {f: getattr(a, f) for f in _FIELDS}


def _overrides(value: Any, where: str) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence) or not all(isinstance(v, str) and "=" in v for v in value):
        raise ConfigError(f"{where}: give a list of key=value overrides, got {value!r}")
    return tuple(value)


def ablation_from_dict(data: Any, label: str) -> Ablation:
    """Validate an ablation YAML's mapping (see the module docstring)."""
    where = f"ablation {label}"
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: must hold a mapping")
    unknown = set(data) - set(_FIELDS)
    if unknown:
        raise ConfigError(f"{where}: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(_FIELDS)})")
    base = _overrides(data.get("base", ()), f"{where}: base")
    algos = [o.split("=", 1)[1] for o in base if o.startswith("algo=")]
    if not algos or not ALGORITHMS.get(algos[-1]) or not ALGORITHMS[algos[-1]].learns:
        learners = ", ".join(n for n, s in ALGORITHMS.items() if s.learns)
        raise ConfigError(f"{where}: base: needs algo=LEARNER (allowed: {learners})")
    variants = data.get("variants")
    if not isinstance(variants, Mapping) or not variants:
        raise ConfigError(f"{where}: variants: give a mapping of variant name -> list of overrides")
    variants = {str(k): _overrides(v or (), f"{where}: variants.{k}") for k, v in variants.items()}
    seeds = data.get("seeds", (0, 1, 2))
    if isinstance(seeds, str) or not isinstance(seeds, Sequence) or not seeds or not all(isinstance(s, int) for s in seeds):
        raise ConfigError(f"{where}: seeds: give a non-empty list of integers, got {seeds!r}")
    reference = str(data.get("reference", next(iter(variants))))
    if reference not in variants:
        raise ConfigError(f"{where}: reference: {reference!r} is not a variant (allowed: {', '.join(variants)})")
    classical = tuple(data.get("classical", ()))
    for m in classical:
        if m not in ALGORITHMS or ALGORITHMS[m].learns:
            raise ConfigError(f"{where}: classical: {m!r} unknown (allowed: "
                              f"{', '.join(n for n, s in ALGORITHMS.items() if not s.learns)})")
    episodes = data.get("episodes", 20)
    if not isinstance(episodes, int) or episodes < 1:
        raise ConfigError(f"{where}: episodes: must be a positive integer, got {episodes!r}")
    quick = data.get("quick") or {}
    if not isinstance(quick, Mapping) or set(quick) - (set(_FIELDS) - {"name", "quick"}):
        raise ConfigError(f"{where}: quick: must be a mapping of the keys above (not name or quick)")
    return Ablation(str(data.get("name", label)), str(data.get("doc", "")), base, variants, tuple(seeds),
                    str(data.get("suite", "allocation")), episodes, int(data.get("eval_seed", 0)), reference, classical,
                    dict(quick))


def load_ablation(name_or_path: str | Path) -> Ablation:
    """A shipped study (``configs/ablation/NAME.yaml``) or a YAML path."""
    path = config_file(name_or_path, "ablation")
    if not path.exists():
        raise ConfigError(f"ablation: {str(name_or_path)!r} unknown (allowed: {', '.join(shipped('ablation'))}, "
                          "or a .yaml path)")
    return ablation_from_dict(yaml.safe_load(path.read_text()), path.stem)


def _arl(argv: list[str]) -> None:
    from .cli import main

    if main(argv) != 0:
        raise RuntimeError(f"arl {' '.join(argv)} failed (its error is printed above)")


def _evaluation(out: Path, ab: Ablation, algos: Sequence[str], extra: Sequence[str] = ()) -> Path:
    """``out`` after the suite benchmark of ``algos`` there (run only if ``suite.json`` is missing)."""
    if not (out / "suite.json").exists():
        _arl(["benchmark", f"suite={ab.suite}", f"algos=[{','.join(algos)}]", f"eval.episodes={ab.episodes}",
              f"eval.seed={ab.eval_seed}", "eval.progress=false", "overwrite=true", *extra, f"output={out}"])
    return out


def _train(run: Path, overrides: Sequence[str]) -> None:
    """Train one (variant, seed) from scratch into ``run``; mark it finished and drop its
    ``last.pt`` (replay buffer included, ~0.5 GB; an ablation run is never resumed, only retrained)."""
    from .train import last_checkpoint

    _arl(["train", *overrides, "train.progress=false", "overwrite=true", f"output={run}"])
    last_checkpoint(run).unlink(missing_ok=True)
    (run / TRAINED).touch()


def run_folder(output: Path, variant: str, seed: int) -> Path:
    return Path(output) / variant / f"seed_{seed}"


def run_ablation(ab: Ablation, output: str | Path) -> list[dict]:
    """Train and evaluate every (variant, seed) not done yet, evaluate the classical methods, and
    write the tables and the figure; returns the rows of ``ablation.csv``."""
    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    for variant, overrides in ab.variants.items():
        for seed in ab.seeds:
            run = run_folder(output, variant, seed)
            if not (run / TRAINED).exists():
                _train(run, [*ab.base, *overrides, f"seed={seed}"])
            _evaluation(run / "eval", ab, [ab.algo], [f"checkpoint={run / 'checkpoints' / 'best.pt'}"])
    if ab.classical:
        _evaluation(output / "classical", ab, ab.classical)
    rows = ablation_rows(ab, output)
    write_ablation(ab, output, rows)
    return rows


def _suite_scores(folder: Path) -> dict[str, dict[str, dict]]:
    """scenario -> method -> its summary, from a suite benchmark's folder (scenarios every method played)."""
    suite, results = read_suite(folder)
    return {name: {e.method: e.summary() for e in evaluations}
            for name, evaluations in results.items() if name not in suite["left_out"]}


def ablation_rows(ab: Ablation, output: Path) -> list[dict]:
    """One row per (variant or classical method, seed, scenario) from the evaluations in ``output``."""
    rows = []

    def add(label: str, seed: int | str, folder: Path, method: str) -> None:
        for scenario, methods in _suite_scores(folder).items():
            m = methods[method]
            rows.append({"variant": label, "seed": seed, "scenario": scenario, "tct_norm": m[SCORE],
                         "ec_kj": m["ec_mean"] / 1000, "sr": m["sr"]})

    for variant in ab.variants:
        for seed in ab.seeds:
            add(variant, seed, run_folder(output, variant, seed) / "eval", ab.algo)
    for method in ab.classical:
        add(method, "-", output / "classical", method)
    return rows


def common_scenarios(rows: Sequence[dict]) -> list[str]:
    """The scenarios every variant and classical method of ``rows`` played (a learned agent skips
    those with another team size)."""
    played = [{r["scenario"] for r in rows if r["variant"] == v} for v in dict.fromkeys(r["variant"] for r in rows)]
    return sorted(set.intersection(*played))


def score_matrix(rows: Sequence[dict], label: str, scenarios: Sequence[str], key: str = "tct_norm") -> np.ndarray:
    """``(seeds, scenarios)`` values of ``key`` for one variant."""
    mine = [r for r in rows if r["variant"] == label]
    seeds = sorted({r["seed"] for r in mine}, key=str)
    value = {(r["seed"], r["scenario"]): r[key] for r in mine}
    return np.array([[value[(s, c)] for c in scenarios] for s in seeds])


def summarize(ab: Ablation, rows: Sequence[dict]) -> list[dict]:
    """Per variant (then per classical method), over the scenarios all of them played: IQM over
    seeds × scenarios with its stratified bootstrap 95% CI, the mean and std of the per-seed means,
    mean EC and SR, and Welch's test of the per-seed means against the reference variant (p is NaN
    with fewer than two seeds) with its Holm-adjusted p over the variants tested."""
    scenarios = common_scenarios(rows)
    ref = score_matrix(rows, ab.reference, scenarios).mean(axis=1)
    out = []
    for label in [*ab.variants, *ab.classical]:
        scores = score_matrix(rows, label, scenarios)
        per_seed = scores.mean(axis=1)
        lo, hi = stratified_bootstrap_ci(scores, iqm)
        t, p = welch_test(per_seed, ref) if label != ab.reference and len(per_seed) > 1 and len(ref) > 1 else (np.nan, np.nan)
        ec = score_matrix(rows, label, scenarios, "ec_kj")
        sr = score_matrix(rows, label, scenarios, "sr")
        out.append({"variant": label, "seeds": len(per_seed), "iqm": iqm(scores), "ci_low": lo, "ci_high": hi,
                    "mean": float(per_seed.mean()), "std": float(per_seed.std(ddof=1)) if len(per_seed) > 1 else 0.0,
                    "ec_kj": float(ec.mean()), "sr": float(sr.mean()), "welch_t": t, "welch_p": p,
                    "classical": label in ab.classical})
    for s, adjusted in zip(out, holm([s["welch_p"] for s in out])):
        s["holm_p"] = adjusted
    return out


def ablation_table(ab: Ablation, summary: Sequence[dict], scenarios: Sequence[str]) -> str:
    """Markdown of :func:`summarize`'s rows."""
    lines = [f"Ablation `{ab.name}` of `{ab.algo}`: {len(ab.seeds)} training seeds per variant, suite `{ab.suite}`, "
             f"{ab.episodes} episodes per scenario on eval.seed {ab.eval_seed}, over the scenarios every row played "
             f"({', '.join(scenarios)}). Score: normalized censored TCT "
             "(lower is better); IQM over seeds × scenarios with a stratified bootstrap 95% CI; mean ± std of the "
             f"per-seed means; Welch's test of the per-seed means against `{ab.reference}`, with p adjusted by "
             "Holm's method over the variants tested.", "",
             "| variant | seeds | IQM [95% CI] | mean ± std | EC (kJ) | SR (%) | Welch vs reference (t, p, Holm p) |",
             "|---|---|---|---|---|---|---|"]
    for s in summary:
        welch = "—" if np.isnan(s["welch_p"]) else f"{s['welch_t']:+.2f}, {s['welch_p']:.3f}, {s['holm_p']:.3f}"
        label = f"{s['variant']} (classical)" if s["classical"] else s["variant"]
        lines.append(f"| {label} | {s['seeds']} | {s['iqm']:.3f} [{s['ci_low']:.3f}, {s['ci_high']:.3f}] "
                     f"| {s['mean']:.3f} ± {s['std']:.3f} | {s['ec_kj']:.1f} | {s['sr']:.1f} | {welch} |")
    return "\n".join(lines) + "\n"


def write_ablation(ab: Ablation, output: Path, rows: Sequence[dict]) -> str:
    """``ablation.csv``, ``ablation.md`` and ``ablation.png`` in ``output``; returns the markdown."""
    from .plots import interval_chart

    write_csv(output / "ablation.csv", rows)
    summary = summarize(ab, rows)
    text = ablation_table(ab, summary, common_scenarios(rows))
    (output / "ablation.md").write_text(text)
    interval_chart([(s["variant"], s["iqm"], s["ci_low"], s["ci_high"]) for s in summary], output / "ablation.png",
                   xlabel="normalized censored TCT (IQM, 95% CI)", title=f"ablation {ab.name} ({ab.algo}, suite {ab.suite})")
    return text
