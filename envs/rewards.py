"""The reward: the paper's hierarchical terms as functions of the per-robot event signals.

``R = tau + t + c``: task completion ``+tau`` per own completed task, time efficiency ``-k`` per
elapsed simulated second, collaboration ``+lam x progress`` (team or individual credit), plus our
optional energy penalty ``-mu`` per joule and our marginal completion (``+tau`` per own completed
task, scaled by how much sooner the robot could reach its depot than any other robot able to
take it). A reward is a list of :class:`Term` built from one config mapping ``{term name: {its
parameters}}`` (the ``terms:`` of ``configs/reward/*.yaml``) by :func:`reward_terms`; the TorchRL
transforms (``arl.transforms``) and the PettingZoo env both compute their reward from these same
terms, so a reward setting means the same thing everywhere.
The simulator itself computes no reward. Terms use only arithmetic, so they work on numpy arrays
and torch tensors alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import yaml

from ..configs import CONFIG_ROOT
from .codes import Event
from .schema import ConfigError

DEFAULT_REWARD = "hierarchical"  # the paper's reward: configs/reward/hierarchical.yaml


@dataclass(frozen=True)
class Term:
    """One reward term: ``weight x event`` for the robot's event signal ``event`` in the step."""

    name: str  # the term's name in logs and configs
    event: str  # the event signal it reads (a name of :class:`~arl.envs.codes.Event`)
    weight: float  # signed: a penalty has a negative weight

    def __call__(self, events: Mapping[str, Any]) -> Any:
        return self.weight * events[self.event]


def task_completion(tau: float = 1.0) -> Term:
    """+tau for each task the robot completed in the step."""
    return Term("task_completion", Event.TASKS_COMPLETED, float(tau))


def marginal_completion(tau: float = 1.0) -> Term:
    """+tau x the robot's lead for each task it completed in the step: how much sooner than any
    other robot able to lift the block it could reach the depot when it claimed the task, over
    ``foresight.LEAD_HORIZON`` and within [0, 1] (1 when no other robot could take it). A cheap
    marginal contribution: a task another robot would have started as soon pays nothing."""
    return Term("marginal_completion", Event.MARGINAL, float(tau))


def time_efficiency(k: float = 0.01) -> Term:
    """-k per simulated second that the step took."""
    return Term("time_efficiency", Event.ELAPSED, -float(k))


def collaboration(lam: float = 10.0, credit: str = "team") -> Term:
    """+lam per share of the structure completed, by the team (``credit="team"``) or by the robot
    itself (``credit="individual"``)."""
    if credit not in ("team", "individual"):
        raise ConfigError(f"reward.terms.collaboration.credit: {credit!r} not allowed (allowed: team, individual)")
    return Term("collaboration", Event.TEAM_PROGRESS if credit == "team" else Event.PROGRESS, float(lam))


def energy_penalty(mu: float = 1e-4) -> Term:
    """-mu per joule the robot used in the step (ours, not in the paper)."""
    return Term("energy", Event.ENERGY, -float(mu))


TERMS: dict[str, Callable[..., Term]] = {
    "task_completion": task_completion,
    "marginal_completion": marginal_completion,
    "time_efficiency": time_efficiency,
    "collaboration": collaboration,
    "energy": energy_penalty,
}


def reward_terms(config: Mapping[str, Mapping[str, Any] | None], prefix: str = "reward.terms") -> list[Term]:
    """``{term name: {its parameters}}`` -> the validated terms, in the given order."""
    if not config:
        raise ConfigError(f"{prefix}: give at least one term (allowed: {', '.join(TERMS)})")
    out = []
    for name, params in config.items():
        if name not in TERMS:
            raise ConfigError(f"{prefix}.{name}: unknown reward term (allowed: {', '.join(TERMS)})")
        params = dict(params or {})
        try:
            out.append(TERMS[name](**params))
        except TypeError as exc:
            raise ConfigError(f"{prefix}.{name}: bad parameters {params} ({exc})") from None
    return out


def total_reward(terms: list[Term], events: Mapping[str, Any]) -> Any:
    """The per-robot reward: the sum of the terms over the step's event signals."""
    return sum(term(events) for term in terms)


def reward_config(name_or_terms: str | Path | Mapping[str, Any]) -> dict[str, Any]:
    """The ``terms`` mapping of a shipped reward (``configs/reward/NAME.yaml``), a reward YAML
    file, or a terms mapping given directly."""
    if isinstance(name_or_terms, Mapping):
        return dict(name_or_terms)
    path = Path(name_or_terms)
    if path.suffix not in (".yaml", ".yml"):
        folder = CONFIG_ROOT / "reward"
        path = folder / f"{name_or_terms}.yaml"
        if not path.is_file():
            allowed = ", ".join(sorted(p.stem for p in folder.glob("*.yaml")))
            raise ConfigError(f"reward: {str(name_or_terms)!r} unknown (allowed: {allowed})")
    if not path.is_file():
        raise ConfigError(f"reward: file {path} not found")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, Mapping) or not isinstance(data.get("terms"), Mapping):
        raise ConfigError(f"reward: file {path} must hold a mapping with a 'terms' mapping")
    return dict(data["terms"])
