"""``cbba``: the Consensus-Based Bundle Algorithm (Choi, Brunet & How, IEEE T-RO 2009), decentralized.

At every decision epoch the robots that take tasks run CBBA among themselves; robots that are busy
are left out: they are committed to their task (planning for them, from ``free_at`` and
``free_pos``, is what the centralized ``lookahead`` does).

- **Bundle construction.** Each robot greedily adds to its bundle, up to ``bundle_length`` tasks,
  the task of best marginal score that outbids the winning bid it knows (ties: lower robot index),
  inserting it where in its path it scores best. A path's score is the time-discounted reward
  ``sum_k discount ** C_k``, ``C_k`` the estimated completion time of its k-th task, each leg set
  out from the pose where the previous task ends (``ctx.estimate``: travel to the best depot and
  its queue, carrying, handling). Each bid is capped at the robot's previous bid (Johnson, Choi,
  Ponda & How, CDC 2012), so bids along a bundle never rise and consensus converges even where the
  marginal gain does not diminish.
- **Consensus.** Every round, each robot sends its winning bids, winners and timestamps to every
  other robot; each message is lost with probability ``faults.comm_dropout``. A receiver applies
  the paper's update / reset / leave table; a robot outbid on a bundle task drops it and every task
  it added after it, then rebuilds. Rounds repeat until all robots hold the same winners and bids
  or ``max_rounds`` pass; without consensus robots act on their own bundles and the env's
  tie-break settles a clash.

A robot can only do a task offered in one of its slots and legal under the mask, so only such a
task may head its path; later tasks may be any task offered to a deciding robot (the lookahead).
Later tasks are only blocks the robot can lift (``payload_limit``, ``block_mass``); a robot with
empty slots was offered every open block it can lift, so its bundle keeps to its offers. A path
must fit the battery: the sum of
its tasks' energies (each with the way to a charger and the reserve, so it errs on the safe side).
Each robot takes the first task of its path; the others follow the shared battery rule. Solve time
is measured. Information used (context fields): each deciding robot's ``offers``, ``battery`` and
the mask, ``payload_limit``, ``block_mass``, ``estimate`` for its own tasks, the bids it hears,
``comm_dropout``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...envs.schema import param
from ..base import BatteryRuleConfig, DecisionContext, Policy, TaskEstimator, default_actions, slot_of, takes_tasks

_NONE = -1  # no winner known


@dataclass
class CBBAConfig(BatteryRuleConfig):
    bundle_length: int = param(3, ge=1)  # most tasks in a robot's bundle; 1 = a consensus auction of single tasks
    discount: float = param(0.99, gt=0.0, lt=1.0)  # reward of a task done C s from now: discount ** C
    max_rounds: int = param(50, ge=1)  # consensus rounds per decision epoch at most


class _Legs:
    """One robot's estimates of every candidate task from where it stands and from the pose where
    any candidate task ends (keyed by depot and task), asked of the estimator on first use."""

    def __init__(self, estimate: TaskEstimator, robot: int, tasks: np.ndarray) -> None:
        self._estimate, self._robot, self._tasks = estimate, robot, tasks
        self._rows: dict = {}
        self._ends: dict = {}
        self._ask([None])
        self._ask([(d, a) for a, d in enumerate(self._rows[None][1])])  # every task's end, reached from here

    def _ask(self, keys: list) -> None:
        start = None if keys == [None] else np.array([self._ends[k] for k in keys])
        est = self._estimate(np.full(len(keys), self._robot), self._tasks, start)
        for key, eta, depot, energy, end in zip(keys, est.eta, est.depot, est.energy, est.end):
            self._rows[key] = (eta.tolist(), depot.tolist(), energy.tolist())
            for a, d in enumerate(self._rows[key][1]):
                self._ends.setdefault((d, a), end[a])

    def row(self, key) -> tuple[list[float], list[int], list[float]]:
        """(eta, depot, energy) of every candidate from the start ``key`` (None: where it stands)."""
        if key not in self._rows:
            self._ask([key])
        return self._rows[key]


class _Bidder:
    """One robot's side of CBBA: its bundle (tasks in the order it bid for them), its path (the
    order it would do them) and how it scores paths."""

    def __init__(self, legs: _Legs, pool: list[int], heads: set[int], battery: float, cfg: CBBAConfig) -> None:
        self.legs, self.pool, self.heads, self.battery, self.cfg = legs, pool, heads, battery, cfg
        self.bundle: list[int] = []
        self.path: list[int] = []

    def walk(self, tasks: list[int], state: tuple = (0.0, 0.0, 0.0, None)) -> tuple:
        """(completion time, energy, score, end key) after doing ``tasks`` from ``state``."""
        t, e, s, key = state
        for a in tasks:
            eta, depot, energy = self.legs.row(key)
            t, e = t + eta[a], e + energy[a]
            s, key = s + self.cfg.discount**t, (depot[a], a)
        return t, e, s, key

    def best_insertion(self, j: int, prefixes: list[tuple]) -> tuple[float, int]:
        """(marginal score, path position) of inserting task ``j`` where it scores best (0, -1 if
        nowhere fits: the battery, or only an offered task may head the path)."""
        base, best = prefixes[-1][2], (0.0, -1)
        for n in range(0 if j in self.heads else 1, len(self.path) + 1):
            _, e, s, _ = self.walk([j, *self.path[n:]], prefixes[n])
            if e <= self.battery and s - base > best[0]:
                best = (s - base, n)
        return best

    def build(self, me: int, y: np.ndarray, z: np.ndarray) -> None:
        """Phase 1: add tasks that outbid the known winners until the bundle is full or none does."""
        while len(self.bundle) < self.cfg.bundle_length:
            prefixes = [(0.0, 0.0, 0.0, None)]
            for a in self.path:
                prefixes.append(self.walk([a], prefixes[-1]))
            cap = y[self.bundle[-1]] if self.bundle else np.inf
            best_gain, best_j, best_n = 0.0, -1, -1
            for j in self.pool:
                if j in self.bundle:
                    continue
                gain, n = self.best_insertion(j, prefixes)
                gain = min(gain, cap)
                if n >= 0 and gain > best_gain and _outbids(gain, me, y[j], z[j]):
                    best_gain, best_j, best_n = gain, j, n
            if best_j < 0:
                return
            self.bundle.append(best_j)
            self.path.insert(best_n, best_j)
            y[best_j], z[best_j] = best_gain, me

    def release(self, me: int, y: np.ndarray, z: np.ndarray) -> None:
        """Drop the first bundle task another robot won and every task added after it (its own
        bids on those were made given the lost one, so they are withdrawn)."""
        lost = next((n for n, j in enumerate(self.bundle) if z[j] != me), None)
        if lost is None:
            return
        for j in self.bundle[lost + 1 :]:
            if z[j] == me:
                y[j], z[j] = 0.0, _NONE
        dropped = set(self.bundle[lost:])
        self.bundle = self.bundle[:lost]
        self.path = [j for j in self.path if j not in dropped]


def _outbids(bid: float, me: int, y: float, z: int) -> bool:
    return bid > y or (bid == y and (z == _NONE or me < z))


def _rule(i: int, k: int, zk: int, yk: float, zi: int, yi: float, sk: np.ndarray, si: np.ndarray) -> str:
    """Receiver ``i``'s action on one task after sender ``k``'s message (CBBA's Table I): 'update'
    (take the sender's winner and bid), 'reset' (no winner) or 'leave'. ``sk``/``si``: the
    timestamps of what each has last heard from every robot."""
    newer = lambda m: sk[m] > si[m]  # noqa: E731
    beats = yk > yi or (yk == yi and zk < zi)
    if zk == k:
        if zi == i:
            return "update" if beats else "leave"
        if zi in (k, _NONE):
            return "update"
        return "update" if newer(zi) or beats else "leave"
    if zk == i:
        if zi == k:
            return "reset"
        return "reset" if zi not in (i, _NONE) and newer(zi) else "leave"
    if zk != _NONE:
        m = zk
        if zi == i:
            return "update" if newer(m) and beats else "leave"
        if zi == k:
            return "update" if newer(m) else "reset"
        if zi in (m, _NONE):
            return "update" if newer(m) else "leave"
        if newer(m) and (newer(zi) or beats):
            return "update"
        return "reset" if newer(zi) and si[m] > sk[m] else "leave"
    if zi == k:
        return "update"
    return "update" if zi not in (i, _NONE) and newer(zi) else "leave"


def consensus_round(r: int, heard: np.ndarray, y: np.ndarray, z: np.ndarray, s: np.ndarray) -> None:
    """Phase 2, one round ``r`` (>= 1): every robot ``i`` hears every robot ``k`` with
    ``heard[k, i]`` and updates its row of winning bids ``y``, winners ``z`` and timestamps ``s``
    in place (senders send what they held at the start of the round)."""
    old_y, old_z, old_s = y.copy(), z.copy(), s.copy()
    n = len(y)
    for i in range(n):
        for k in range(n):
            if k == i or not heard[k, i]:
                continue
            for j in np.flatnonzero((old_z[k] != z[i]) | (old_y[k] != y[i])):
                action = _rule(i, k, old_z[k, j], old_y[k, j], z[i, j], y[i, j], old_s[k], s[i])
                if action == "update":
                    y[i, j], z[i, j] = old_y[k, j], old_z[k, j]
                elif action == "reset":
                    y[i, j], z[i, j] = 0.0, _NONE
            np.maximum(s[i], old_s[k], out=s[i])
            s[i, k] = r


class CBBAPolicy(Policy):
    def __init__(self, cfg: CBBAConfig | None = None) -> None:
        self.cfg = cfg or CBBAConfig()
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.rounds: list[int] = []
        self.agreed: list[bool] = []
        self.solve_s: list[float] = []

    def act(self, ctx: DecisionContext) -> np.ndarray:
        actions = default_actions(ctx, self.cfg)
        robots = np.flatnonzero(takes_tasks(ctx, self.cfg))
        if not robots.size:
            return actions
        if ctx.estimate is None:
            raise ValueError("cbba: the context has no estimate (a TaskEstimator); give hand-made contexts one")
        start = time.perf_counter()
        tasks = np.unique(ctx.offers[robots][ctx.offers[robots] >= 0])
        bidders = [self._bidder(ctx, int(r), tasks) for r in robots]
        n = len(bidders)
        y, z, s = np.zeros((n, len(tasks))), np.full((n, len(tasks)), _NONE), np.zeros((n, n))
        for i, b in enumerate(bidders):
            b.build(i, y[i], z[i])
        rounds = 0
        while n > 1 and rounds < self.cfg.max_rounds and not _agree(y, z):
            rounds += 1
            consensus_round(rounds, self.rng.random((n, n)) >= ctx.comm_dropout, y, z, s)
            for i, b in enumerate(bidders):
                b.release(i, y[i], z[i])
                b.build(i, y[i], z[i])
        self.solve_s.append(time.perf_counter() - start)
        self.rounds.append(rounds)
        self.agreed.append(_agree(y, z))
        for r, b in zip(robots, bidders):
            if b.path:
                actions[r] = slot_of(ctx, int(r), int(tasks[b.path[0]]))
        return actions

    def _bidder(self, ctx: DecisionContext, r: int, tasks: np.ndarray) -> _Bidder:
        offered = ctx.offers[r]
        heads = {int(np.searchsorted(tasks, t)) for t in offered[ctx.action_mask[r, : ctx.actions.k]]}
        full = (offered >= 0).all()
        liftable = ctx.block_mass[tasks] <= ctx.payload_limit[r]
        pool = np.flatnonzero(liftable).tolist() if full else sorted(np.searchsorted(tasks, offered[offered >= 0]).tolist())
        return _Bidder(_Legs(ctx.estimate, r, tasks), pool, heads, float(ctx.battery[r]), self.cfg)

    def stats(self) -> dict[str, float]:
        """Epochs that ran CBBA, consensus rounds per run, the share of runs that reached consensus,
        and the wall time per run."""
        mean = lambda x: float(np.mean(x)) if x else 0.0  # noqa: E731
        return {"auctions": float(len(self.rounds)), "rounds": mean(self.rounds), "agreed": mean(self.agreed),
                "solve_ms": 1000 * mean(self.solve_s)}


def _agree(y: np.ndarray, z: np.ndarray) -> bool:
    """Whether every robot holds the same winners and winning bids (consensus)."""
    return bool((z == z[0]).all() and (y == y[0]).all())
