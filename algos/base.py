"""The one interface every allocation method implements, learned or rule-based.

A policy sees one :class:`DecisionContext` per decision epoch of one site and returns one action
per robot through the env's action space and mask, so every method is evaluated on equal terms.
The context is a read-only snapshot (frozen, with non-writeable arrays), never the live site:
it holds what the methods are documented to use and nothing else. The shared battery rule keeps
that part identical across the rule-based baselines.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from ..envs.codes import ActionLayout, BlockState
from ..envs.core import Transition
from ..envs.offers import ESTIMATE_INPUTS, task_estimates
from ..envs.schema import param
from ..envs.site import Site
from .errands import free_times


@dataclass
class BatteryRuleConfig:
    """The battery rule every rule-based baseline shares (their configs extend this one)."""

    recharge_below: float = param(0.2, ge=0.0, le=1.0)  # go recharge below this battery share
    recharge_when_idle: bool = True  # with no task offered at all (none open, or none in stock), top up the battery; false: wait


class Estimates(NamedTuple):
    """(M, T) figures of robot i doing task j, as the env's offers compute them."""

    eta: np.ndarray  # estimated completion time (s)
    depot: np.ndarray  # depot it would fetch the block from
    energy: np.ndarray  # battery energy it needs (J), the way to a charger and the reserve included
    end: np.ndarray  # (M, T, 2) the placing pose where the task ends (m)


class TaskEstimator:
    """The env's task estimates for any robot, task and starting point, so planners can chain
    tasks (start the next one at the pose where the last ends) and plan for robots that are still
    busy. It works on a copy of the site's row taken when the context was made, like the rest of
    the context."""

    __slots__ = ("_store",)

    def __init__(self, site: Site) -> None:
        row = slice(site.row, site.row + 1)
        self._store = SimpleNamespace(scenario=site.scenario,
                                      **{name: _frozen(getattr(site.store, name)[row]) for name in ESTIMATE_INPUTS})

    def __call__(self, robots: np.ndarray, tasks: np.ndarray, start: np.ndarray | None = None) -> Estimates:
        """Estimates of each of ``robots`` doing each of ``tasks``, setting out from ``start``
        ((M, 2); default: where each robot was)."""
        robots = np.asarray(robots, dtype=np.int64).reshape(-1)
        tasks = np.asarray(tasks, dtype=np.int64).reshape(-1)
        eta, depot, energy = task_estimates(self._store, np.zeros(len(robots), dtype=np.int64), robots, tasks, start)
        lay = self._store.scenario.layout
        return Estimates(eta, depot, energy, lay.poses[lay.best_pose[depot, tasks[None, :]]])


@dataclass(frozen=True, slots=True, eq=False)
class DecisionContext:
    """What a policy may look at in one decision epoch of one site (units and meanings of the
    state fields in :mod:`arl.envs.state`). Arrays are read-only copies: writing to one raises."""

    n_robots: int
    actions: ActionLayout  # the action layout: offer slots 0..k-1, then wait, recharge, cont
    time: float  # simulated seconds since reset
    comm_dropout: float  # probability that one message (a broadcast, a plan, a bid) is lost
    observation: np.ndarray  # (n, obs_size) float32, what a learned agent sees
    action_mask: np.ndarray  # (n, n_actions) bool: legal actions
    needs_decision: np.ndarray  # (n,) bool: robots that choose now (all others may only continue)
    status: np.ndarray  # (n,) int: codes.Status
    pos: np.ndarray  # (n, 2) positions (m)
    battery: np.ndarray  # (n,) energy left (J)
    battery_capacity: np.ndarray  # (n,) usable battery energy (J)
    offers: np.ndarray  # (n, k) int: the block offered in each slot, -1 empty
    offer_eta: np.ndarray  # (n, k) estimated completion time of each offer (s)
    offer_valid: np.ndarray  # (n, k) bool: the battery covers the offer and the way to a charger after it
    block_state: np.ndarray  # (n_blocks,) int: codes.BlockState
    task_queue: np.ndarray  # open blocks, highest priority first (lower layers, then row-major order)
    task: np.ndarray  # (n,) int: the block each robot fetches, carries or places, -1 none
    payload_limit: np.ndarray  # (n,) heaviest block each robot can carry (kg)
    block_mass: np.ndarray  # (n_blocks,) (kg)
    block_support: np.ndarray  # (n_blocks,) int: the block each one rests on, -1 on the ground
    free_at: np.ndarray | None  # (n,) when each robot is next free to take a task (s): now if deciding, inf if down (algos.errands); None unless asked for
    free_pos: np.ndarray | None  # (n, 2) where it will be then (m): its task's placing pose, its charger, or where it is; None unless asked for
    estimate: TaskEstimator | None = None  # estimates for any robot, task and start (None in hand-made contexts)


def _frozen(x: np.ndarray) -> np.ndarray:
    out = np.array(x)
    out.flags.writeable = False
    return out


def decision_context(site: Site, tr: Transition, errands: bool = True) -> DecisionContext:
    """The read-only context of ``site`` after the reset or step that returned ``tr``; with
    ``errands`` false it leaves out ``free_at`` and ``free_pos`` (None), which cost a quarter of
    an env step to estimate and only methods that declare ``Policy.needs_errands`` read."""
    st = site.state
    free_at, free_pos = free_times(site) if errands else (None, None)
    return DecisionContext(
        n_robots=site.n,
        actions=site.actions,
        time=site.time,
        comm_dropout=site.cfg.faults.comm_dropout,
        observation=_frozen(tr.observation),
        action_mask=_frozen(tr.action_mask),
        needs_decision=_frozen(site.needs_decision),
        status=_frozen(st.status),
        pos=_frozen(st.pos),
        battery=_frozen(st.battery),
        battery_capacity=_frozen(st.battery_capacity),
        offers=_frozen(st.offers),
        offer_eta=_frozen(st.offer_eta),
        offer_valid=_frozen(st.offer_valid),
        block_state=_frozen(st.block_state),
        task_queue=_frozen(np.flatnonzero(st.block_state == BlockState.OPEN)),
        task=_frozen(st.task),
        payload_limit=_frozen(st.payload_limit),
        block_mass=_frozen(st.block_mass),
        block_support=_frozen(site.structure.support),
        free_at=None if free_at is None else _frozen(free_at),
        free_pos=None if free_pos is None else _frozen(free_pos),
        estimate=TaskEstimator(site),
    )


class Policy(ABC):
    """An allocation method. Capability flags let tests and runners pick valid combinations."""

    learns: bool = False  # trained from experience (needs a checkpoint to evaluate)
    needs_state: bool = False  # uses the global state (centralized)
    needs_errands: bool = False  # reads ctx.free_at / ctx.free_pos (the harness computes them only for such methods)

    def reset(self, seed: int) -> None:
        """Called at the start of every episode with the policy's seed for it."""

    @abstractmethod
    def act(self, ctx: DecisionContext) -> np.ndarray:
        """(n,) int actions, legal under ``ctx.action_mask``."""

    def stats(self) -> dict[str, float]:
        """Method-specific per-episode figures (e.g. planner solve time); empty by default."""
        return {}


def default_actions(ctx: DecisionContext, rule: BatteryRuleConfig) -> np.ndarray:
    """Every robot's action when it takes no task: ``continue`` when busy; for a deciding robot,
    ``recharge`` when its battery is below ``rule.recharge_below`` of capacity, when some slot is
    offered but none is valid (the battery cannot cover it), or when nothing is offered and
    ``rule.recharge_when_idle``; else ``wait`` (falling back to whichever of the two is legal)."""
    act, mask = ctx.actions, ctx.action_mask
    actions = np.full(ctx.n_robots, act.cont, dtype=np.int64)
    low = ctx.battery < rule.recharge_below * ctx.battery_capacity
    no_task = ~mask[:, : act.k].any(axis=1)
    offered = (ctx.offers >= 0).any(axis=1)
    want_charge = (low | (no_task & (offered | rule.recharge_when_idle))) & mask[:, act.recharge]
    choice = np.where(want_charge | ~mask[:, act.wait], act.recharge, act.wait)
    actions[ctx.needs_decision] = choice[ctx.needs_decision]
    return actions


def takes_tasks(ctx: DecisionContext, rule: BatteryRuleConfig) -> np.ndarray:
    """Deciding robots that should be given a task: some slot is valid and the battery is fine."""
    act, mask = ctx.actions, ctx.action_mask
    low = ctx.battery < rule.recharge_below * ctx.battery_capacity
    return ctx.needs_decision & mask[:, : act.k].any(axis=1) & ~(low & mask[:, act.recharge])


def slot_of(ctx: DecisionContext, robot: int, task: int) -> int:
    """The candidate slot in which ``task`` is offered to ``robot`` (-1 if it is not)."""
    hits = np.flatnonzero(ctx.offers[robot] == task)
    return int(hits[0]) if hits.size else -1
