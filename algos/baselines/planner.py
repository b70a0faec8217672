"""``planner``: a centralized planner that solves a minimum-cost assignment at decision events.

A central process with the global state replans whenever robots need a decision (and at most once
every ``replan_interval`` simulated seconds; robots that decide in between wait). It assigns the
deciding robots to the open tasks offered to them with ``scipy.optimize.linear_sum_assignment`` over
each robot's estimated completion time (travel to the best depot, expected depot queueing, carrying,
picking, placing and lifting). It is a single point of failure: each robot receives its assignment
with probability ``1 - faults.comm_dropout`` and otherwise waits for the next plan. The wall time of
every solve is measured. Information used (context fields): every robot's ``offers``, ``offer_eta``,
``battery`` and the mask, ``time``, ``comm_dropout``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ...envs.schema import param
from ..base import BatteryRuleConfig, DecisionContext, Policy, default_actions, slot_of, takes_tasks

_UNREACHABLE = 1e9


@dataclass
class PlannerConfig(BatteryRuleConfig):
    replan_interval: float = param(0.0, ge=0.0, le=float("inf"))  # shortest simulated time between two replannings (s)


class PlannerPolicy(Policy):
    needs_state = True

    def __init__(self, cfg: PlannerConfig | None = None) -> None:
        self.cfg = cfg or PlannerConfig()
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.last_plan = -np.inf
        self.solve_s: list[float] = []

    def act(self, ctx: DecisionContext) -> np.ndarray:
        actions = default_actions(ctx, self.cfg)
        robots = np.flatnonzero(takes_tasks(ctx, self.cfg))
        if not robots.size:
            return actions
        if ctx.time - self.last_plan < self.cfg.replan_interval:
            actions[robots] = ctx.actions.wait
            return actions
        start = time.perf_counter()
        valid = ctx.action_mask[robots, : ctx.actions.k]
        tasks = np.unique(ctx.offers[robots][valid])
        cost = np.full((len(robots), len(tasks)), _UNREACHABLE)
        rows, slots = np.nonzero(valid)
        cols = np.searchsorted(tasks, ctx.offers[robots[rows], slots])
        cost[rows, cols] = ctx.offer_eta[robots[rows], slots]
        assigned_rows, assigned_cols = linear_sum_assignment(cost)
        self.solve_s.append(time.perf_counter() - start)
        self.last_plan = ctx.time
        heard = self.rng.random(len(assigned_rows)) >= ctx.comm_dropout
        for i, j, ok in zip(assigned_rows, assigned_cols, heard):
            if cost[i, j] >= _UNREACHABLE:
                continue
            r = int(robots[i])
            actions[r] = slot_of(ctx, r, int(tasks[j])) if ok else ctx.actions.wait
        return actions

    def stats(self) -> dict[str, float]:
        solves = np.array(self.solve_s) if self.solve_s else np.zeros(1)
        return {"replans": float(len(self.solve_s)), "solve_ms": 1000 * float(solves.mean())}
