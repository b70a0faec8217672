"""Integer codes of robot status, block state and actions, and boolean lookup tables over them.

Plain ints rather than enums: enum member lookup is too slow for the vectorized physics loop, and
``TABLE[status]`` classifies a whole (B, N) status array in one numpy call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class Status:
    """Robot status codes."""

    IDLE = 0  # needs a decision
    TO_DEPOT = 1
    QUEUE_DEPOT = 2
    PICKING = 3
    TO_SITE = 4
    PLACING = 5
    TO_CHARGER = 6
    QUEUE_CHARGER = 7
    CHARGING = 8
    WAITING = 9
    FAILED = 10  # temporarily down, will be repaired
    DEAD = 11  # failed for good, or battery depleted


STATUS_NAMES = tuple(n for n, _ in sorted(((k.lower(), v) for k, v in vars(Status).items() if k.isupper()), key=lambda kv: kv[1]))
N_STATUS = len(STATUS_NAMES)


@dataclass(frozen=True)
class ActionLayout:
    """A robot's discrete actions: ``k`` offer slots ``0 .. k-1``, then wait, recharge, continue."""

    k: int

    @property
    def wait(self) -> int:
        return self.k

    @property
    def recharge(self) -> int:
        return self.k + 1

    @property
    def cont(self) -> int:
        return self.k + 2

    @property
    def n(self) -> int:
        return self.k + 3


class BlockState:
    """Block (task) state codes."""

    LOCKED = 0  # its support is not placed yet
    OPEN = 1  # available: supported and nobody has claimed it
    CLAIMED = 2  # a robot is on its way to fetch it
    CARRIED = 3  # on a robot
    PLACED = 4


def _lookup(*codes: int) -> np.ndarray:
    table = np.zeros(N_STATUS, dtype=bool)
    table[list(codes)] = True
    return table


MOVING = _lookup(Status.TO_DEPOT, Status.TO_SITE, Status.TO_CHARGER)
DOWN = _lookup(Status.FAILED, Status.DEAD)
WORKING = _lookup(Status.TO_DEPOT, Status.QUEUE_DEPOT, Status.PICKING, Status.TO_SITE, Status.PLACING)
IDLING = _lookup(Status.IDLE, Status.WAITING)
CHARGE_ERRAND = _lookup(Status.TO_CHARGER, Status.QUEUE_CHARGER, Status.CHARGING)  # on a charging errand
PHASE = np.stack([WORKING, IDLING, DOWN], axis=1).astype(float)  # (N_STATUS, 3): which clock runs
UP = (~DOWN).astype(float)  # 1.0 where a robot draws idle power


class Event:
    """Names of the per-robot event signals a step reports (rewards are computed from them)."""

    TASKS_COMPLETED = "tasks_completed"  # tasks the robot completed in the step
    ELAPSED = "elapsed"  # simulated seconds the step took
    PROGRESS = "progress"  # share of the structure the robot completed in the step
    TEAM_PROGRESS = "team_progress"  # share of the structure the team completed in the step
    ENERGY = "energy"  # joules the robot used in the step
    CONFLICTS = "conflicts"  # times the robot lost a task it accepted to another robot
    # summed over the tasks the robot completed in the step: its lead at the claim over
    # foresight.LEAD_HORIZON, within [0, 1]
    MARGINAL = "marginal"


EVENT_NAMES = (Event.TASKS_COMPLETED, Event.ELAPSED, Event.PROGRESS, Event.TEAM_PROGRESS, Event.ENERGY, Event.CONFLICTS,
               Event.MARGINAL)
