"""``lookahead``: a centralized rolling-horizon assignment that also plans for robots and tasks
that become free soon.

Like ``planner``, a central process replans whenever robots need a decision (at most once every
``replan_interval`` simulated seconds; robots that decide in between wait) with
``scipy.optimize.linear_sum_assignment``. Its rows are the deciding robots that take tasks plus the
busy robots that will be free within ``horizon`` seconds (their errand's remaining time,
``ctx.free_at``; a robot that will need a recharge then is left out); its columns are the open tasks
plus the locked ones that open within the horizon (their support is being placed by a robot that
will be done by then). The cost of robot i doing task j is the task's completion time from now:
the start delay (until the robot is free and the task open) plus the env's estimated completion
time from where the robot will be (``ctx.estimate`` from ``ctx.free_pos``; a deciding robot's
offers carry the same figure). A deciding robot can do only its valid offers now and the tasks that
open later; a robot is never given a block it cannot carry or whose energy its battery (full after
a charge) does not cover.

Objective: the sum of the planned tasks' completion times. With no more robots than tasks every row
gets a task and this is the robots' total busy time until their next task is done (what the team's
throughput, and so the makespan, depends on); with more robots than tasks every task gets a robot
and the sum is that of the tasks' completion times. A makespan-like objective (minimise the latest
completion in the plan) would leave every robot but the one finishing last free to take any task,
however slow, and waste their time; the rolling horizon already keeps the plan's end in view.

A deciding robot takes its assigned task if it is offered to it now; if the plan gives it a task
that opens later, or nothing (its best task goes to a robot that will be free sooner), it waits
and the plan is made again when it decides next. So that no robot waits for a busy robot that does
not come (one stalled in congestion keeps looking "nearly done"), one that the plan has kept
waiting for ``max_wait`` seconds takes the cheapest of its offered tasks that no other deciding
robot takes (``max_wait`` 0: deciding robots never wait while such a task is left, the plan only
keeps tasks for the robots that are free soon from them). A single point of failure like the
planner: each robot receives its assignment with probability ``1 - faults.comm_dropout`` and
otherwise waits. With ``horizon`` 0 it is the planner, and so it is where a context has no
estimator (hand-made ones). Per episode it reports its replans, the mean wall time of a solve, the
waits it planned and the tasks taken after ``max_wait`` (``stats()``). Information used (context
fields): ``offers``, ``offer_eta``, the mask, ``battery``, ``battery_capacity``, ``status``,
``free_at``, ``free_pos``, ``task``, ``block_state``, ``block_support``, ``payload_limit``,
``block_mass``, ``estimate``, ``time``, ``comm_dropout``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.optimize import linear_sum_assignment

from ...envs.codes import CHARGE_ERRAND, BlockState, Status
from ...envs.schema import param
from ..base import BatteryRuleConfig, DecisionContext, Policy, default_actions, takes_tasks

_UNREACHABLE = 1e9


@dataclass
class LookaheadConfig(BatteryRuleConfig):
    horizon: float = param(20.0, ge=0.0, le=float("inf"))  # plan for robots and tasks free within this time (s); 0: planner
    replan_interval: float = param(0.0, ge=0.0, le=float("inf"))  # shortest simulated time between two replannings (s)
    max_wait: float = param(10.0, ge=0.0, le=float("inf"))  # longest the plan keeps a robot with an offer waiting (s)


class Assignment(NamedTuple):
    """One planning problem: rows (robots), columns (tasks), their costs."""

    robots: np.ndarray  # (M,) robots planned for
    tasks: np.ndarray  # (T,) tasks planned
    cost: np.ndarray  # (M, T) completion time from now (s); _UNREACHABLE where the robot cannot do the task
    slot: np.ndarray  # (M, T) the slot in which a deciding robot is offered the task now; -1 none


def assignment_problem(ctx: DecisionContext, deciding: np.ndarray, horizon: float, recharge_below: float) -> Assignment:
    """The costs of the ``deciding`` robots (which take tasks now) and of the robots free within
    ``horizon`` doing the open tasks and the tasks open within ``horizon`` (only the deciding
    robots' offers where the context has no estimator); rows and columns nobody can use dropped."""
    k, now = ctx.actions.k, ctx.time
    valid = ctx.action_mask[deciding, :k]
    offered = np.unique(ctx.offers[deciding][valid])
    robots, tasks, open_at = deciding, offered, np.full(len(offered), now)
    if ctx.estimate is not None:
        charged = CHARGE_ERRAND[ctx.status]
        battery = np.where(charged, ctx.battery_capacity, ctx.battery)  # battery when it is free
        soon = ~ctx.needs_decision & (ctx.free_at - now < horizon) & (battery >= recharge_below * ctx.battery_capacity)
        robots = np.union1d(deciding, np.flatnonzero(soon))
        placer = np.full(len(ctx.block_state), -1)
        placer[ctx.task[ctx.task >= 0]] = np.flatnonzero(ctx.task >= 0)
        below = np.where(ctx.block_support >= 0, placer[np.maximum(ctx.block_support, 0)], -1)
        opens = np.where(below >= 0, ctx.free_at[np.maximum(below, 0)], np.inf)
        opens[ctx.block_state == BlockState.OPEN] = now
        soon_open = (ctx.block_state == BlockState.LOCKED) & (opens - now < horizon)
        tasks = np.flatnonzero((ctx.block_state == BlockState.OPEN) | soon_open)
        open_at = opens[tasks]
    cost = np.full((len(robots), len(tasks)), _UNREACHABLE)
    slot = np.full((len(robots), len(tasks)), -1)
    if len(robots) > len(deciding) or len(tasks) > len(offered):
        est = ctx.estimate(robots, tasks, start=ctx.free_pos[robots])
        start = np.maximum(ctx.free_at[robots][:, None], open_at[None, :]) - now
        later = ~ctx.needs_decision[robots][:, None] | (open_at > now)[None, :]
        able = ctx.block_mass[tasks][None, :] <= ctx.payload_limit[robots][:, None]
        able &= np.isfinite(est.eta) & (est.energy <= battery[robots][:, None])  # inf: no depot has the block now
        cost[later & able] = (start + est.eta)[later & able]
    rows, slots = np.nonzero(valid)
    at_row = np.searchsorted(robots, deciding[rows])
    at_col = np.searchsorted(tasks, ctx.offers[deciding[rows], slots])
    cost[at_row, at_col] = ctx.offer_eta[deciding[rows], slots]
    slot[at_row, at_col] = slots
    used_rows, used_cols = (cost < _UNREACHABLE).any(axis=1), (cost < _UNREACHABLE).any(axis=0)
    return Assignment(robots[used_rows], tasks[used_cols], cost[used_rows][:, used_cols], slot[used_rows][:, used_cols])


class LookaheadPolicy(Policy):
    needs_state = True
    needs_errands = True

    def __init__(self, cfg: LookaheadConfig | None = None) -> None:
        self.cfg = cfg or LookaheadConfig()
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.last_plan = -np.inf
        self.solve_s: list[float] = []
        self.waiting_since: dict[int, float] = {}  # robot -> since when the plan keeps it waiting
        self.waits = self.forced = 0

    def act(self, ctx: DecisionContext) -> np.ndarray:
        actions = default_actions(ctx, self.cfg)
        for r in [r for r in self.waiting_since if ctx.status[r] not in (Status.IDLE, Status.WAITING)]:
            del self.waiting_since[r]
        deciding = np.flatnonzero(takes_tasks(ctx, self.cfg))
        if not deciding.size:
            return actions
        if ctx.time - self.last_plan < self.cfg.replan_interval:
            actions[deciding] = ctx.actions.wait
            return actions
        start = time.perf_counter()
        p = assignment_problem(ctx, deciding, self.cfg.horizon, self.cfg.recharge_below)
        rows, cols = linear_sum_assignment(p.cost)
        choice = np.full(len(p.robots), -1)  # the slot each row takes now
        choice[rows] = np.where(p.cost[rows, cols] < _UNREACHABLE, p.slot[rows, cols], -1)
        taken_now = np.zeros(len(p.tasks), dtype=bool)
        taken_now[cols[choice[rows] >= 0]] = True
        heard = np.ones(len(p.robots), dtype=bool)
        heard[rows] = self.rng.random(len(rows)) >= ctx.comm_dropout
        now = np.isin(p.robots, deciding)
        since = np.array([self.waiting_since.get(int(r), ctx.time) for r in p.robots])
        impatient = np.flatnonzero(now & (choice < 0) & (ctx.time - since >= self.cfg.max_wait))
        if impatient.size:
            choice[impatient] = self._leftover(p, taken_now, impatient)
            heard[impatient] = self.rng.random(len(impatient)) >= ctx.comm_dropout
            self.forced += int((choice[impatient] >= 0).sum())
        self.solve_s.append(time.perf_counter() - start)
        self.last_plan = ctx.time
        for i in np.flatnonzero(now):
            r = int(p.robots[i])
            if choice[i] >= 0:
                self.waiting_since.pop(r, None)
                actions[r] = choice[i] if heard[i] else ctx.actions.wait
            else:
                self.waiting_since.setdefault(r, ctx.time)
                self.waits += 1
                actions[r] = ctx.actions.wait
        return actions

    @staticmethod
    def _leftover(p: Assignment, taken: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """The slots ``rows`` take among their offered tasks not ``taken`` by others now (the
        planner's assignment of them; -1 where none is left)."""
        cost = np.where((p.slot[rows] >= 0) & ~taken[None, :], p.cost[rows], _UNREACHABLE)
        out = np.full(len(rows), -1)
        got, cols = linear_sum_assignment(cost)
        out[got] = np.where(cost[got, cols] < _UNREACHABLE, p.slot[rows[got], cols], -1)
        return out

    def stats(self) -> dict[str, float]:
        solves = np.array(self.solve_s) if self.solve_s else np.zeros(1)
        return {"replans": float(len(self.solve_s)), "solve_ms": 1000 * float(solves.mean()),
                "waits": float(self.waits), "forced": float(self.forced)}
