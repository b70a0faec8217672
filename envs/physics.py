"""Lock-step physics of B sites between decision epochs, vectorized over a :class:`SiteStore`.

Every site advances exactly as it would alone: until one of its robots needs a decision,
``physics.max_interval`` has passed (a soft end: a substep may overrun it), its structure is
complete or its time limit is hit. The sites advance together, one substep at a time, each with
its own clock; a site that has reached its epoch stops while the others go on. The velocity
controller, energy, stall and arrival tests run as compiled kernels over the (B, N) robot arrays
(:mod:`arl.envs.kernels`); only pymunk's step and the rare discrete events (a waypoint passed, an
arrival, a due timer, a depleted battery) call back into the individual sites, which the caller
passes in (:class:`SiteCallbacks`; the store itself holds arrays only).

In a substep a site with a moving robot steps its pymunk world by ``physics.dt`` (never by a sliver
under ``kernels.MIN_SUBSTEP * dt``: pymunk's overlap correction scales with 1/h); a site where nothing
moves jumps straight to its next timer, fault or broadcast.
"""

from __future__ import annotations

from typing import Mapping, Protocol, Sequence

import numpy as np

from . import kernels as k
from .store import SiteStore


class SiteCallbacks(Protocol):
    """What :func:`advance` asks of one site (:class:`~arl.envs.site.Site` implements it)."""

    def next_waypoint(self, r: int) -> None: ...

    def check_battery(self) -> None: ...

    def handle_arrivals(self, arrived: np.ndarray, give_up: np.ndarray) -> None: ...

    def process_timers(self) -> None: ...


def advance(store: SiteStore, sites: Sequence[SiteCallbacks] | Mapping[int, SiteCallbacks], rows: np.ndarray) -> None:
    """Advance the sites at ``rows`` of ``store`` to their next decision epochs; ``sites[b]`` is
    the site of row ``b``."""
    sc = store.scenario
    cfg = sc.cfg
    shape = store.status.shape
    t_end = np.minimum(store.clock + cfg.physics.max_interval, store.time_limit)
    active = np.zeros(shape[0], dtype=bool)
    active[rows] = True
    h = np.zeros(shape[0])
    stepped, due = np.zeros(shape[0], dtype=bool), np.zeros(shape[0], dtype=bool)
    order = np.zeros(shape[0], dtype=np.int64)
    moving, passed, dying, arrived, give_up = (np.zeros(shape, dtype=bool) for _ in range(5))
    speed, prev2 = np.zeros(shape), np.zeros(shape)
    cmd = np.zeros((*shape, 2))
    energy = cfg.energy
    plan = (store.status, store.clock, t_end, store.placed, sc.n_blocks, store.time_limit,
            store.timer_end, store.next_fault, store.next_broadcast, cfg.physics.dt, active, h, stepped, moving, order)
    waypoints = (moving, store.has_more, store.waypoint, store.pos, passed)
    command = (moving, store.waypoint, store.pos, store.vel, store.waypoint_rest, store.clock, store.sidestep_until,
               store.side_sign, h, store.max_speed, store.max_accel, cmd, speed, prev2)
    accrue = (active, store.status, h, stepped, moving, cmd, prev2, store.mass, store.energy, store.battery,
              store.phase_time, energy.idle_power, cfg.site.charge_power, store.battery_capacity,
              energy.rolling_coeff, energy.gravity, store.drive_efficiency, dying)
    arrivals = (store.status, h, stepped, moving, speed, store.vel, store.pos, store.goal, store.goal_radius,
                store.task, sc.layout.block_xy, cfg.robot.reach, store.clock, store.stall_time, store.pose_stall,
                store.errand_stall, store.sidestep_until, arrived, give_up)
    timers = (active, store.clock, store.timer_end, store.next_fault, store.next_broadcast, due)
    while (n_stepped := k.plan(*plan)) >= 0:
        if k.passed_waypoints(*waypoints):
            for b, r in zip(*np.nonzero(passed)):
                sites[b].next_waypoint(int(r))
        k.command(*command)
        store.worlds.step(order, n_stepped, h, cmd, store.pos, store.vel)
        if k.accrue(*accrue):
            for b in np.flatnonzero(dying.any(axis=1)):
                sites[b].check_battery()
        if k.stalls_and_arrivals(*arrivals):
            for b in np.flatnonzero((arrived | give_up).any(axis=1)):
                sites[b].handle_arrivals(np.flatnonzero(arrived[b]), np.flatnonzero(give_up[b]))
        if k.due_sites(*timers):
            for b in np.flatnonzero(due):
                sites[b].process_timers()
