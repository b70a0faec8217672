"""Lock-step physics of B sites between decision epochs, vectorized over a :class:`SiteStore`.

Every site advances exactly as it would alone: until one of its robots needs a decision,
``physics.max_interval`` has passed (a soft end: a substep may overrun it), its structure is
complete or its time limit is hit. The sites advance together, one substep at a time, each with
its own clock; a site that has reached its epoch stops while the others go on. The velocity
controller, energy, stall and arrival tests run as compiled kernels over the (B, N) robot arrays
(:mod:`arl.envs.kernels`), pymunk's step among them; only the rare discrete events (a waypoint
passed, an arrival, a due timer, a depleted battery, a robot stalled) call back into the individual sites, which the caller
passes in (:class:`SiteCallbacks`; the store itself holds arrays only).

In a substep a site with a moving robot steps its pymunk world by ``physics.dt`` (never by a sliver
under ``kernels.MIN_SUBSTEP * dt``: pymunk's overlap correction scales with 1/h); a site where nothing
moves jumps straight to its next timer, fault or broadcast.
"""

from __future__ import annotations

from typing import Mapping, Protocol, Sequence

import numpy as np

from . import kernels as k
from .store import SiteStore, global_vectors


class SiteCallbacks(Protocol):
    """What :func:`advance` asks of one site (:class:`~arl.envs.site.Site` implements it)."""

    def next_waypoint(self, r: int) -> None: ...

    def check_battery(self) -> None: ...

    def arrive(self, r: int) -> None: ...

    def give_up(self, r: int) -> None: ...

    def reroute(self, r: int) -> None: ...

    def process_faults(self) -> None: ...

    def process_deliveries(self) -> None: ...

    def broadcast(self, progress: np.ndarray) -> None: ...

    def process_timers(self) -> None: ...


def advance(store: SiteStore, sites: Sequence[SiteCallbacks] | Mapping[int, SiteCallbacks], rows: np.ndarray) -> None:
    """Advance the sites at ``rows`` of ``store`` to their next decision epochs; ``sites[b]`` is
    the site of row ``b``."""
    sc = store.scenario
    cfg = sc.cfg
    shape = store.status.shape
    index = np.zeros((3, shape[0]), dtype=np.int64)  # order, due, live: as kernels.substep takes them
    _, due, live = index
    live[: len(rows)] = np.sort(rows)
    counts = np.array([0, len(rows)])  # sites stepping in the substep under way, sites live
    times = np.zeros((2, shape[0]))  # t_end, h
    times[0] = np.minimum(store.clock + cfg.physics.max_interval, store.time_limit)
    stepped = np.zeros(shape[0], dtype=bool)
    flags = np.zeros((6, *shape), dtype=bool)
    passed, dying, arrived, give_up, stuck = flags[1:]
    cmd = np.zeros((*shape, 2))
    energy = cfg.energy
    params = np.array([cfg.physics.dt, energy.idle_power, cfg.site.charge_power, energy.rolling_coeff, energy.gravity,
                       cfg.robot.reach], dtype=float)
    args = (counts, index, store.status, store.clock, times, store.placed, sc.n_blocks, store.time_limit,
            store.timer_end, store.next_fault, store.next_delivery, store.next_broadcast, params, stepped, flags, store.has_more,
            store.waypoint, store.pos, store.vel, store.waypoint_rest, store.sidestep_until, store.side_sign,
            store.max_speed, store.max_accel, cmd, np.zeros((2, *shape)), store.mass, store.energy, store.battery,
            store.phase_time, store.battery_capacity, store.drive_efficiency, store.goal, store.goal_radius,
            store.task, sc.layout.block_xy, store.stall_time, store.pose_stall, store.errand_stall, *store.worlds.args)
    stage = k.PLAN
    while (code := k.substep(stage, *args)) != k.DONE:
        if code == k.PASSED:
            for b, r in _pairs(passed):
                sites[b].next_waypoint(r)
            stage = k.COMMAND
        elif code == k.DYING:
            for b in dying.any(axis=1).nonzero()[0].tolist():
                sites[b].check_battery()
            stage = k.ARRIVALS
        elif code == k.ARRIVED:
            # sites are independent: each one's arrivals, then its give-ups, then its stuck robots, in robot order
            for b, r in _pairs(arrived):
                sites[b].arrive(r)
            for b, r in _pairs(give_up):
                sites[b].give_up(r)
            for b, r in _pairs(stuck):
                sites[b].reroute(r)
            stage = k.DUE
        else:  # each site: its faults, deliveries, then broadcasts (of the progress after them), then timers
            which = due.nonzero()[0]
            codes = list(zip(which.tolist(), due[which].tolist()))
            for b, code in codes:
                if code & k.DUE_FAULT:
                    sites[b].process_faults()
                if code & k.DUE_DELIVERY:
                    sites[b].process_deliveries()
            heard = [b for b, code in codes if code & k.DUE_BROADCAST]
            if heard:
                for b, progress in zip(heard, global_vectors(store, heard)):
                    sites[b].broadcast(progress)
            for b, code in codes:
                if code & k.DUE_TIMER:
                    sites[b].process_timers()
            stage = k.PLAN


def _pairs(flags: np.ndarray) -> zip:
    """(site, robot) index pairs, as Python ints, of the set entries of (B, n) ``flags``."""
    b, r = flags.nonzero()
    return zip(b.tolist(), r.tolist())

