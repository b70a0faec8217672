"""One evaluation harness for every method: same scenarios, same episode seeds, same metrics.

Episode ``i`` of an evaluation with ``eval.seed = s`` always uses seed ``episode_seeds(s, n)[i]``
for the site (structure layout, spawn positions, fault draws, broadcast losses, sensor noise) and a
separate derived seed for the policy's own randomness, so every method sees exactly the same
episodes. TCT is reported two ways: over successful episodes only (``tct_*``), and censored
(``tct_censored_*``), where a failed episode counts at the time limit; both also divided by the
scenario's completion-time lower bound (``tct_normalized_*``, ``tct_censored_normalized_*``), so
scenarios of different sizes compare. Task success (``task_success_*``) is the share of accepted
tasks that were completed, a mean over the episodes with at least one claim; the accepted tasks
that were not are counted by how they were lost (``tasks_lost_fault``, ``tasks_lost_give_up``)
or still held at the episode's end (``tasks_held``); see :meth:`arl.envs.site.Site.episode_metrics`.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from tqdm import tqdm

from .algos.base import DecisionContext, Policy, decision_context
from .envs.config import SiteConfig
from .envs.core import EnvCore
from .envs.schema import param
from .stats import censored_tct, mean_std_ci

EPISODE_FIELDS = (
    "method",
    "episode",
    "seed",
    "success",
    "tct",
    "time",
    "time_limit",
    "lower_bound",
    "tct_normalized",
    "energy",
    "blocks_placed",
    "blocks_total",
    "conflicts",
    "invalid_actions",
    "gave_up",
    "claims",
    "tasks_completed",
    "tasks_lost_fault",
    "tasks_lost_give_up",
    "tasks_held",
    "task_success",
    "idle_fraction",
    "utilization",
    "downtime_share",
    "decisions",
    "decision_ms",
)


@dataclass
class EvalConfig:
    """The ``eval:`` section: how many episodes, on which seeds."""

    episodes: int = param(20, ge=1, noun="an integer")  # episodes per method; every method gets the same seeds
    seed: int = param(0, ge=0, noun="an integer")  # the episode seeds derive from it
    progress: bool = True  # show a progress bar over episodes


def episode_seeds(seed: int, episodes: int) -> list[int]:
    """The site seeds of an evaluation: a fixed function of ``eval.seed``."""
    return [int(s) for s in np.random.SeedSequence([seed, 0xA11]).generate_state(episodes)]


def policy_seed(site_seed: int) -> int:
    """The policy's own seed for an episode, derived from (and distinct from) the site seed."""
    return int(np.random.SeedSequence([site_seed, 0xB0B]).generate_state(1)[0])


@dataclass
class Evaluation:
    """Per-episode rows and the summary of one method on one scenario."""

    method: str
    rows: list[dict] = field(default_factory=list)

    def censored(self) -> list[float]:
        """Per episode: TCT, a failed episode counted at its time limit (s)."""
        return censored_tct([r["tct"] for r in self.rows], [r["success"] for r in self.rows],
                            [r["time_limit"] for r in self.rows])

    def censored_normalized(self) -> list[float]:
        """Per episode: censored TCT over the scenario's lower bound."""
        return [t / r["lower_bound"] for t, r in zip(self.censored(), self.rows)]

    def summary(self) -> dict:
        col = lambda k: [r[k] for r in self.rows]  # noqa: E731
        out: dict = {"method": self.method, "episodes": len(self.rows)}
        ok = [r["tct"] for r in self.rows if r["success"]]
        for name, values in (
            ("tct", ok),
            ("tct_censored", self.censored()),
            ("tct_normalized", [r["tct_normalized"] for r in self.rows if r["success"]]),
            ("tct_censored_normalized", self.censored_normalized()),
            ("ec", col("energy")),
            ("conflicts", col("conflicts")),
            ("task_success", col("task_success")),  # NaN (no claims) episodes left out
            ("claims", col("claims")),
            ("tasks_completed", col("tasks_completed")),
            ("tasks_lost_fault", col("tasks_lost_fault")),
            ("tasks_lost_give_up", col("tasks_lost_give_up")),
            ("tasks_held", col("tasks_held")),
            ("idle_fraction", col("idle_fraction")),
            ("utilization", col("utilization")),
            ("decision_ms", col("decision_ms")),
        ):
            m, s, h = mean_std_ci(values)
            out.update({f"{name}_mean": m, f"{name}_std": s, f"{name}_ci95": h})
        out["sr"] = 100.0 * float(np.mean(col("success"))) if self.rows else float("nan")
        out["blocks_placed_mean"] = float(np.mean(col("blocks_placed"))) if self.rows else float("nan")
        out["lower_bound"] = float(np.mean(col("lower_bound"))) if self.rows else float("nan")
        extra = [k for k in (self.rows[0] if self.rows else {}) if k.startswith("policy_")]
        for k in extra:
            out[f"{k}_mean"] = float(np.mean(col(k)))
        return out


def run_episode(core: EnvCore, policy: Policy, seed: int,
                on_decision: Callable[[DecisionContext, np.ndarray], None] | None = None) -> dict:
    """Play one episode; return its metrics row. ``on_decision(ctx, actions)``, if given, sees
    every decision epoch's context and the actions chosen in it (for traces of an episode)."""
    tr = core.reset(seed)
    policy.reset(policy_seed(seed))
    act_s, decisions = 0.0, 0
    while not (tr.terminated or tr.truncated):
        ctx = decision_context(core.site, tr, policy.needs_errands)
        start = time.perf_counter()
        actions = policy.act(ctx)
        act_s += time.perf_counter() - start
        if on_decision is not None:
            on_decision(ctx, actions)
        decisions += int(ctx.needs_decision.sum())
        tr = core.step(actions)
    m = core.site.episode_metrics()
    row = {k: m[k] for k in EPISODE_FIELDS if k in m}
    row.update(
        {
            "seed": seed,
            "decisions": decisions,
            "decision_ms": 1000 * act_s / max(decisions, 1),
        }
    )
    row.update({f"policy_{k}": v for k, v in policy.stats().items()})
    return row


def evaluate(
    cfg: SiteConfig,
    method: str,
    make_policy: Callable[[], Policy],
    episodes: int,
    seed: int,
    progress: bool = True,
) -> Evaluation:
    """Run ``episodes`` episodes of one method on one scenario."""
    core = EnvCore(cfg)
    policy = make_policy()
    result = Evaluation(method)
    seeds = episode_seeds(seed, episodes)
    for i, s in enumerate(tqdm(seeds, desc=f"{method} on {cfg.name}", disable=not progress, leave=False)):
        row = run_episode(core, policy, s)
        result.rows.append({"method": method, "episode": i, **row})
    return result


def recorded(summary: dict, key: str) -> float:
    """A summary's ``key``; NaN where a summary recorded before that metric existed (results/)
    lacks it."""
    return summary.get(key, float("nan"))


def _fmt(mean: float, std: float, digits: int = 1) -> str:
    return "n/a" if np.isnan(mean) else f"{mean:.{digits}f} ± {std:.{digits}f}"


def _stat(summary: dict, name: str, scale: float = 1.0, digits: int = 1) -> str:
    return _fmt(scale * recorded(summary, f"{name}_mean"), scale * recorded(summary, f"{name}_std"), digits)


def one_decimal(value: float, unit: str = "") -> str:
    """``value`` to one decimal followed by ``unit``, or ``n/a`` where it is NaN (nothing measured it)."""
    return "n/a" if np.isnan(value) else f"{value:.1f}{unit}"


def markdown_table(summaries: Sequence[dict], scenario: str) -> str:
    """Table-1-style markdown: TCT (successful episodes and censored, in seconds and over the lower
    bound), EC, SR, task success and how accepted tasks were lost, conflicts, decision time."""
    bound = recorded(summaries[0], "lower_bound") if summaries else float("nan")
    lines = [
        f"Scenario `{scenario}`, {summaries[0]['episodes'] if summaries else 0} episodes per method "
        "(mean ± std; ±CI is the 95% t interval of the mean).",
        "TCT (s) is over successful episodes; censored TCT counts failed episodes at the time limit; "
        f"norm. = divided by the scenario's completion-time lower bound ({one_decimal(bound)} s).",
        "Task success: accepted tasks completed over accepted (episodes with claims); tasks lost: accepted tasks "
        "dropped per episode because their robot went down, given up after stalling, or still held at the end.",
        "",
        "| method | TCT (s) | censored TCT (s) | norm. TCT | norm. censored TCT | EC (kJ) | SR (%) "
        "| task success (%) | tasks lost (fault / give-up / held) | conflicts | decision (ms) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summaries:
        lost = " / ".join(one_decimal(recorded(s, f"{k}_mean")) for k in ("tasks_lost_fault", "tasks_lost_give_up", "tasks_held"))
        lines.append(
            f"| {s['method']} | {_fmt(s['tct_mean'], s['tct_std'])} (±{s['tct_ci95']:.1f}) "
            f"| {_fmt(s['tct_censored_mean'], s['tct_censored_std'])} "
            f"| {_stat(s, 'tct_normalized', digits=2)} | {_stat(s, 'tct_censored_normalized', digits=2)} "
            f"| {_fmt(s['ec_mean'] / 1000, s['ec_std'] / 1000)} (±{s['ec_ci95'] / 1000:.2f}) "
            f"| {s['sr']:.1f} | {_stat(s, 'task_success', scale=100)} | {lost} "
            f"| {s['conflicts_mean']:.1f} | {s['decision_ms_mean']:.3f} |"
        )
    return "\n".join(lines)


def write_csv(path: Path, rows: Sequence[dict]) -> None:
    """``rows`` as a CSV file, one column per key any row has (in order of first appearance; a
    row without a key leaves its cell empty)."""
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(dict.fromkeys(k for r in rows for k in r)))
        writer.writeheader()
        writer.writerows(rows)


def read_finished(out: Path, methods: Sequence[str], episodes: int) -> list[Evaluation] | None:
    """The evaluations :func:`write_results` left in ``out``, if they hold exactly ``methods`` with
    ``episodes`` episodes each (a finished scenario of an interrupted run); ``None`` otherwise."""
    if not (out / "metrics.json").is_file() or not (out / "episodes.csv").is_file():
        return None
    summaries = json.loads((out / "metrics.json").read_text())["methods"]
    if [m["method"] for m in summaries] != list(methods) or any(m["episodes"] != episodes for m in summaries):
        return None
    return read_episodes(out / "episodes.csv")


def read_episodes(path: Path) -> list[Evaluation]:
    """The per-method evaluations of an ``episodes.csv`` that :func:`write_results` wrote, in its
    order (numbers as floats; a cell a method leaves empty is not in its rows)."""
    evaluations: dict[str, Evaluation] = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            evaluations.setdefault(row["method"], Evaluation(row["method"])).rows.append(
                {k: v if k == "method" else float(v) for k, v in row.items() if v != ""})
    return list(evaluations.values())


def write_results(out: Path, evaluations: Sequence[Evaluation], scenario: str) -> dict:
    """Write ``metrics.json`` (per-method summaries), ``episodes.csv`` and ``table.md``."""
    out.mkdir(parents=True, exist_ok=True)
    summaries = [e.summary() for e in evaluations]
    (out / "metrics.json").write_text(json.dumps({"scenario": scenario, "methods": summaries}, indent=2))
    write_csv(out / "episodes.csv", [r for e in evaluations for r in e.rows])
    table = markdown_table(summaries, scenario)
    (out / "table.md").write_text(table + "\n")
    return {"summaries": summaries, "table": table}
