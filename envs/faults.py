"""Fault schedules: when each robot breaks down, is repaired, or fails for good.

Schedules are drawn once at reset from their own random stream, before any action is taken, so
every allocation method sees exactly the same fault draws for the same seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import FaultConfig


@dataclass
class FaultSchedule:
    """Per robot: a sorted list of (fail, repair) intervals and a permanent-failure time."""

    downtime: list[list[tuple[float, float]]]
    permanent: np.ndarray  # (n_robots,) time of permanent failure, inf if never

    def events(self) -> list[tuple[float, int, str]]:
        """All fault events as time-ordered ``(time, robot, kind)`` with kind fail|repair|die."""
        out = [(t, r, "die") for r, t in enumerate(self.permanent) if np.isfinite(t)]
        for r, intervals in enumerate(self.downtime):
            for start, end in intervals:
                out.append((start, r, "fail"))
                out.append((end, r, "repair"))
        order = {"die": 0, "fail": 1, "repair": 2}
        return sorted(out, key=lambda e: (e[0], e[1], order[e[2]]))


def draw_schedule(cfg: FaultConfig, n_robots: int, horizon: float, rng: np.random.Generator) -> FaultSchedule:
    """Alternating renewal process per robot with mean repair ``cfg.mean_repair_time`` and mean
    time between failures chosen so the long-run down share is ``cfg.downtime_fraction``;
    ``round(permanent_fraction * n_robots)`` robots, chosen at random, die at a uniform time in
    the first half of the horizon."""
    downtime: list[list[tuple[float, float]]] = [[] for _ in range(n_robots)]
    f = cfg.downtime_fraction
    if f > 0:
        mttr = cfg.mean_repair_time
        mtbf = mttr * (1 - f) / f
        for r in range(n_robots):
            t = rng.exponential(mtbf)
            while t < horizon:
                end = t + rng.exponential(mttr)
                downtime[r].append((float(t), float(end)))
                t = end + rng.exponential(mtbf)
    permanent = np.full(n_robots, np.inf)
    n_dead = int(round(cfg.permanent_fraction * n_robots))
    if n_dead:
        who = rng.choice(n_robots, size=n_dead, replace=False)
        permanent[who] = rng.uniform(0.0, horizon / 2, size=n_dead)
    return FaultSchedule(downtime=downtime, permanent=permanent)
