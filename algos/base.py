"""The one interface every allocation method implements, learned or rule-based.

A policy sees one :class:`DecisionContext` per decision epoch of one site and returns one action
per robot through the env's action space and mask, so every method is evaluated on equal terms.
Rule-based baselines may read the site's public state (offers, their estimates, batteries); each
documents exactly what it uses. The shared battery rule keeps that part identical across them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..envs.schema import param
from ..envs.site import Site


@dataclass
class BatteryRuleConfig:
    """The battery rule every rule-based baseline shares (their configs extend this one)."""

    recharge_below: float = param(0.2, ge=0.0, le=1.0)  # go recharge below this battery share


@dataclass
class DecisionContext:
    """What a policy may look at in one decision epoch."""

    site: Site  # read-only: the simulator state after the last step
    observation: np.ndarray  # (n, obs_size) float32, what a learned agent sees
    action_mask: np.ndarray  # (n, n_actions) bool


class Policy(ABC):
    """An allocation method. Capability flags let tests and runners pick valid combinations."""

    learns: bool = False  # trained from experience (needs a checkpoint to evaluate)
    needs_state: bool = False  # uses the global state (centralized)

    def reset(self, site: Site, seed: int) -> None:
        """Called at the start of every episode with the episode's seed."""

    @abstractmethod
    def act(self, ctx: DecisionContext) -> np.ndarray:
        """(n,) int actions, legal under ``ctx.action_mask``."""

    def stats(self) -> dict[str, float]:
        """Method-specific per-episode figures (e.g. planner solve time); empty by default."""
        return {}


def default_actions(ctx: DecisionContext, recharge_below: float) -> np.ndarray:
    """Every robot's action when it takes no task: ``continue`` when busy; for a deciding robot,
    ``recharge`` when its battery is below ``recharge_below`` of capacity or no slot is valid,
    else ``wait`` (falling back to whichever of the two is legal)."""
    site, mask = ctx.site, ctx.action_mask
    actions = np.full(site.n, site.actions.cont, dtype=np.int64)
    deciding = site.needs_decision
    low = site.battery < recharge_below * site.cfg.robot.battery_capacity
    no_task = ~mask[:, : site.k].any(axis=1)
    want_charge = (low | no_task) & mask[:, site.actions.recharge]
    choice = np.where(want_charge | ~mask[:, site.actions.wait], site.actions.recharge, site.actions.wait)
    actions[deciding] = choice[deciding]
    return actions


def takes_tasks(ctx: DecisionContext, recharge_below: float) -> np.ndarray:
    """Deciding robots that should be given a task: some slot is valid and the battery is fine."""
    site, mask = ctx.site, ctx.action_mask
    low = site.battery < recharge_below * site.cfg.robot.battery_capacity
    return site.needs_decision & mask[:, : site.k].any(axis=1) & ~(low & mask[:, site.actions.recharge])


def slot_of(site: Site, robot: int, task: int) -> int:
    """The candidate slot in which ``task`` is offered to ``robot`` (-1 if it is not)."""
    hits = np.flatnonzero(site.offers[robot] == task)
    return int(hits[0]) if hits.size else -1
