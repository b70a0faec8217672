"""Scenario suites: named scenarios that ``arl benchmark suite=NAME`` runs every method on, with
the same episode seeds, and the aggregate over them.

A suite is ``configs/suite/NAME.yaml`` (a Hydra group: ``suite=NAME``; :func:`load_suite` also reads
any YAML path): a ``name``, a ``doc`` and
``scenarios``, a mapping from each scenario's name to ``env`` (a shipped scenario it builds on),
``doc`` (what it tests) and any :class:`~arl.envs.config.SiteConfig` fields to change (nested as
in ``configs/env/``; ``structure`` may be a shipped name, a file or a ``gen:`` spec); and
optionally ``params``, per method the parameters chosen for the suite (on selection seeds, by
``benchmarks/select_baseline_params.py``), which replace the method's config defaults, or the
name of another suite whose ``params`` apply; and optionally ``split``: ``test`` (the default:
results are reported on it), ``validation`` (decisions between recipes are made on it) or
``selection`` (training may choose ``best.pt`` on it, ``train.eval_suite``: the only split it
takes, so that nothing is selected on the sets that decide or report). A scenario
may not set ``obs``: observations belong to the agent, so the command line's ``env.obs`` applies
to every scenario (a learned agent is evaluated with the layout it was trained on).

Scenarios of different sizes aggregate through the **normalized TCT**: censored TCT over the
scenario's completion-time lower bound. The aggregate of a method is the mean over scenarios of
its mean over episodes (every scenario weighs the same), with a stratified bootstrap 95% CI:
episodes are resampled within each scenario, with the same draws for every method, since all
methods play the same episodes. A scenario's **leverage** says how much allocation matters on it:
(PTQ - best classical) / PTQ and (best classical - lower bound) / lower bound, on censored TCT.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from .configs import config_file, shipped
from .envs.config import ConfigError, SiteConfig, load_scenario
from .evaluation import Evaluation, one_decimal, read_episodes
from .registry import algorithm_config

CLASSICAL = ("planner", "lookahead", "cbba", "auction", "greedy")  # the best classical method is the best of these
N_BOOT = 10_000  # bootstrap resamples of the aggregate's CI


@dataclass(frozen=True)
class SuiteScenario:
    name: str
    doc: str
    site: SiteConfig


@dataclass(frozen=True)
class Suite:
    name: str
    doc: str
    scenarios: tuple[SuiteScenario, ...]
    params: Mapping[str, Mapping[str, Any]]  # method -> the parameters chosen for this suite
    split: str = "test"  # one of SPLITS: results are reported on it (test), recipes decided (validation) or best.pt chosen (selection)


SPLITS = ("test", "validation", "selection")


def suite_names() -> list[str]:
    """Names of the suites shipped in ``configs/suite/``."""
    return shipped("suite")


def _suite_path(name_or_path: str | Path) -> Path:
    path = config_file(name_or_path, "suite")
    if not path.exists():
        if Path(name_or_path).suffix not in (".yaml", ".yml"):
            raise ConfigError(f"suite: {str(name_or_path)!r} unknown (allowed: {', '.join(suite_names())}, or a .yaml path)")
        raise ConfigError(f"suite: file {path} not found")
    return path


def _params(data: Mapping[str, Any], label: str) -> dict[str, dict[str, Any]]:
    """A suite's validated ``params`` (following a reference to another suite's)."""
    params = data.get("params") or {}
    if isinstance(params, str):  # the parameters chosen for another suite
        params = yaml.safe_load(_suite_path(params).read_text()).get("params") or {}
    params = {str(m): dict(p) for m, p in params.items()}
    for method, fields in params.items():
        algorithm_config(method, fields, prefix=f"suite {label}: params.{method}")
    return params


def suite_params(suite: str | Path) -> dict[str, dict[str, Any]]:
    """The parameters chosen for a shipped suite (or a suite YAML), per method: what
    ``arl benchmark params=SUITE`` gives the methods of a benchmark outside that suite."""
    path = _suite_path(suite)
    return _params(yaml.safe_load(path.read_text()) or {}, path.stem)


def load_suite(suite: str | Path | Mapping[str, Any], obs: Mapping[str, Any] | None = None,
               faults: Mapping[str, Any] | None = None, decision: Mapping[str, Any] | None = None) -> Suite:
    """The validated suite from a shipped name, a YAML path or the YAML's mapping (as Hydra
    composes the ``suite`` group); ``obs`` (every scenario's observation settings) and ``faults``
    (replacing every scenario's own faults) come from the command line, ``decision`` (every
    scenario's decision settings) from a training run that evaluates on the suite."""
    if isinstance(suite, Mapping):
        data, label = suite, str(suite.get("name", "?"))
    else:
        path = _suite_path(suite)
        data, label = yaml.safe_load(path.read_text()), path.stem
    if not isinstance(data, Mapping) or not isinstance(data.get("scenarios"), Mapping) or not data["scenarios"]:
        raise ConfigError(f"suite {label}: must hold a mapping with a non-empty 'scenarios' mapping")
    params = _params(data, label)
    split = data.get("split", "test")
    if split not in SPLITS:
        raise ConfigError(f"suite {label}: split must be one of {', '.join(SPLITS)}, got {split!r}")
    scenarios = []
    for name, entry in data["scenarios"].items():
        where = f"suite {label}: scenarios.{name}"
        if not isinstance(entry, Mapping) or "env" not in entry:
            raise ConfigError(f"{where}: must be a mapping with 'env' (a shipped scenario) and its changes")
        fields = {k: v for k, v in entry.items() if k not in ("env", "doc")}
        if "obs" in fields:
            raise ConfigError(f"{where}.obs: not allowed (observations are the agent's: set env.obs on the command line)")
        fields["name"] = str(name)
        if obs is not None:
            fields["obs"] = dict(obs)
        if faults is not None:
            fields["faults"] = dict(faults)
        if decision is not None:
            fields["decision"] = dict(decision)
        try:
            site = load_scenario(entry["env"], **fields)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        scenarios.append(SuiteScenario(str(name), str(entry.get("doc", "")), site))
    return Suite(str(data.get("name", label)), str(data.get("doc", "")), tuple(scenarios), params, split)


def team_size_skips(suite: Suite, algo: str, n_agents: int, shared: bool) -> dict[str, str]:
    """The scenarios of ``suite`` an agent of ``n_agents`` independent networks (not ``shared``)
    cannot play, each with the reason: independent networks need their own team size."""
    if shared:
        return {}
    return {s.name: f"{algo} has {n_agents} independent networks, the scenario {s.site.n_robots} robots"
            for s in suite.scenarios if s.site.n_robots != n_agents}


def _interval(boot: np.ndarray, undefined: bool) -> tuple[float, float]:
    """The percentile 95% interval of bootstrap draws; NaN when it is ``undefined``."""
    if undefined:
        return float("nan"), float("nan")
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return float(lo), float(hi)


def interval(lo: float, hi: float, spec: str = ".3f") -> str:
    """``[lo, hi]`` formatted with ``spec``, or ``[n/a]`` for an undefined (NaN) interval."""
    return "[n/a]" if np.isnan(lo) or np.isnan(hi) else f"[{lo:{spec}}, {hi:{spec}}]"


def aggregate(results: Mapping[str, Sequence[Evaluation]], n_boot: int = N_BOOT, seed: int = 0,
              drawn: bool = False) -> list[dict]:
    """Per method (in the order of the first scenario): mean normalized TCT over scenarios with
    its bootstrap 95% CI, mean EC (kJ) with the same CI, SR (%), its normalized TCT per
    scenario and, when a classical method took part, its difference in normalized TCT to the best
    classical one on the aggregate, with the paired bootstrap 95% CI of that difference (the same
    draws for every method). Every scenario must hold the same methods.

    For a suite's fixed scenarios the bootstrap is stratified: episodes are resampled within each
    scenario. Its CIs are NaN where a scenario has a single episode, which adds no spread: the
    interval would be too narrow (of zero width when every scenario has one) and read as
    certainty. With ``drawn`` the scenarios are a sample of a distribution (validation sets) and
    it is a cluster bootstrap: the scenarios are resampled with their means over episodes (whose
    spread holds the episodes' too), so the CIs exist with one episode per scenario; they are NaN
    with fewer than two scenarios."""
    scenarios = list(results)
    methods = [e.method for e in results[scenarios[0]]]
    for s in scenarios:
        if [e.method for e in results[s]] != methods:
            raise ValueError(f"scenario {s!r}: methods {[e.method for e in results[s]]} differ from {methods}")
    undefined = len(scenarios) < 2 if drawn else min(len(results[s][0].rows) for s in scenarios) < 2
    rng = np.random.default_rng(seed)
    if drawn:
        picked = rng.integers(len(scenarios), size=(n_boot, len(scenarios)))
    else:
        draws = {s: rng.integers(len(results[s][0].rows), size=(n_boot, len(results[s][0].rows))) for s in scenarios}

    def resample(values: Mapping[str, np.ndarray]) -> np.ndarray:
        """The ``n_boot`` bootstrap means over scenarios of one method's per-episode ``values``."""
        if drawn:
            return np.array([values[s].mean() for s in scenarios])[picked].mean(axis=1)
        return np.mean([values[s][draws[s]].mean(axis=1) for s in scenarios], axis=0)

    out, boots = [], {}
    for i, method in enumerate(methods):
        per = {"tct_norm": {s: np.asarray(results[s][i].censored_normalized()) for s in scenarios},
               "ec": {s: np.asarray([r["energy"] for r in results[s][i].rows]) / 1000 for s in scenarios}}
        row: dict = {"method": method, "scenarios": len(scenarios),
                     "episodes": sum(len(results[s][i].rows) for s in scenarios)}
        for key, values in per.items():
            boot = resample(values)
            boots[method, key] = boot
            lo, hi = _interval(boot, undefined)
            row.update({f"{key}_mean": float(np.mean([values[s].mean() for s in scenarios])),
                        f"{key}_ci_lo": lo, f"{key}_ci_hi": hi})
        row["sr"] = float(np.mean([100 * np.mean([r["success"] for r in results[s][i].rows]) for s in scenarios]))
        row["tct_norm_by_scenario"] = {s: float(per["tct_norm"][s].mean()) for s in scenarios}
        out.append(row)
    classical = [r for r in out if r["method"] in CLASSICAL]
    if classical:  # paired: every method played the same episodes, and the draws are shared
        best = min(classical, key=lambda r: r["tct_norm_mean"])["method"]
        for row in out:
            lo, hi = _interval(boots[row["method"], "tct_norm"] - boots[best, "tct_norm"], undefined)
            row.update({"vs_best_classical": best, "vs_best_mean": row["tct_norm_mean"] - out[methods.index(best)]["tct_norm_mean"],
                        "vs_best_ci_lo": lo, "vs_best_ci_hi": hi})
    return out


def leverage(summaries: Sequence[dict]) -> dict:
    """How much allocation matters on one scenario, from its per-method summaries (censored TCT):
    PTQ's, the best classical method's and the lower bound, and the two gaps; NaN where PTQ or
    every classical method is missing."""
    tct = {s["method"]: s["tct_censored_mean"] for s in summaries}
    classical = [m for m in CLASSICAL if m in tct]
    best = min(classical, key=tct.__getitem__) if classical else None
    bound = summaries[0]["lower_bound"]
    ptq, best_tct = tct.get("ptq", float("nan")), tct[best] if best else float("nan")
    return {"ptq": ptq, "best_classical": best, "best_tct": best_tct, "lower_bound": bound,
            "ptq_gap": (ptq - best_tct) / ptq, "bound_gap": (best_tct - bound) / bound}


def suite_table(suite: Suite, results: Mapping[str, Sequence[Evaluation]], rows: Sequence[dict],
                skip: Mapping[str, str]) -> str:
    """Markdown: the leverage of every scenario, then the aggregate (over the scenarios every
    method played) and each method's normalized TCT per scenario."""
    episodes = len(next(e for e in results.values() if e)[0].rows)
    names = [n for n in results if n not in skip]
    lines = [f"Suite `{suite.name}`: {len(results)} scenarios, {episodes} episodes per method and scenario, same seeds.",
             "Normalized TCT = censored TCT / the scenario's lower bound; the aggregate is the mean over scenarios, "
             "[95% CI] by a stratified bootstrap over episodes."]
    lines += [f"Scenario `{n}` is left out of the aggregate: {why}." for n, why in skip.items()]
    lines += ["",
             "| scenario | lower bound (s) | PTQ (s) | best classical (s) | (PTQ − best) / PTQ | (best − bound) / bound |",
             "|---|---|---|---|---|---|"]
    for name, evaluations in results.items():
        if not evaluations:
            continue
        lev = leverage([e.summary() for e in evaluations])
        best = f"{lev['best_tct']:.1f} ({lev['best_classical']})" if lev["best_classical"] else "n/a"
        lines.append(f"| {name} | {lev['lower_bound']:.1f} | {one_decimal(lev['ptq'])} | {best} "
                     f"| {one_decimal(100 * lev['ptq_gap'], '%')} | {one_decimal(100 * lev['bound_gap'], '%')} |")
    best = rows[0].get("vs_best_classical") if rows else None
    lines += ["", f"| method | norm. TCT [95% CI] | − {best or 'best classical'} [paired 95% CI] | EC (kJ) [95% CI] | SR (%) | "
              + " | ".join(names) + " |", "|---" * (5 + len(names)) + "|"]
    for r in rows:
        per = " | ".join(f"{r['tct_norm_by_scenario'][s]:.3f}" for s in names)
        diff = f"{r['vs_best_mean']:+.3f} {interval(r['vs_best_ci_lo'], r['vs_best_ci_hi'], '+.3f')}" if best else "n/a"
        lines.append(f"| {r['method']} | {r['tct_norm_mean']:.3f} {interval(r['tct_norm_ci_lo'], r['tct_norm_ci_hi'])} "
                     f"| {diff} | {r['ec_mean']:.1f} {interval(r['ec_ci_lo'], r['ec_ci_hi'], '.1f')} | {r['sr']:.1f} | {per} |")
    return "\n".join(lines)


def write_suite(out: Path, suite: Suite, results: Mapping[str, Sequence[Evaluation]],
                skip: Mapping[str, str] | None = None) -> str:
    """Write ``suite.json`` (aggregate rows and each scenario's leverage) and ``suite.md``; return
    the markdown. ``skip`` names the scenarios some method could not play (left out of the
    aggregate). The per-scenario tables are written by the caller into ``out/SCENARIO/``."""
    skip = dict(skip or {})
    rows = aggregate({n: e for n, e in results.items() if n not in skip})
    table = suite_table(suite, results, rows, skip)
    lev = {name: leverage([e.summary() for e in evaluations]) for name, evaluations in results.items() if evaluations}
    (out / "suite.json").write_text(json.dumps({"suite": suite.name, "params": suite.params, "aggregate": rows,
                                                  "leverage": lev, "left_out": skip}, indent=2))
    (out / "suite.md").write_text(table + "\n")
    return table


def read_suite(folder: Path) -> tuple[dict, dict[str, list[Evaluation]]]:
    """The output folder of a suite benchmark, as :func:`write_suite` and its caller left it: the
    ``suite.json`` and, per scenario with results, the evaluations of the methods that played it
    (a scenario in ``suite.json``'s ``left_out`` lacks the learned method that could not play it)."""
    if not (folder / "suite.json").is_file():
        raise FileNotFoundError(f"{folder}: no suite.json (the output folder of arl benchmark suite=NAME)")
    suite = json.loads((folder / "suite.json").read_text())
    return suite, {name: read_episodes(folder / name / "episodes.csv") for name in suite["leverage"]
                   if (folder / name / "episodes.csv").is_file()}
