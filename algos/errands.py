"""When each robot is next free to take a task, and where it will be then.

A planner that looks ahead needs, for busy robots too, when their current errand ends and where.
:func:`free_times` estimates it from a site's state with the site's own rules: driving legs at the
speed limit (the distance still to go, minus the radius that counts as arrived, plus the time lost
accelerating and braking), the depot and charger queues served first come first served on their
capacity in the order of the site's queues (which it keeps outside the state arrays), the timed
phases (pick, place, charge, wait) from their timers or from the config. What it cannot foresee:
congestion, side-steps, faults, and a robot giving its errand up.
"""

from __future__ import annotations

import numpy as np

from ..envs.codes import DOWN, N_STATUS, Status
from ..envs.site import Site

_TIMED = np.isin(np.arange(N_STATUS), (Status.PLACING, Status.CHARGING, Status.WAITING))  # free when the timer ends


def leg_time(dist: np.ndarray, speed: np.ndarray, max_speed: np.ndarray, max_accel: np.ndarray,
             radius: np.ndarray) -> np.ndarray:
    """Time (s) to drive a path of ``dist`` metres to within ``radius`` of its end, setting out at
    ``speed``, under the speed and acceleration limits, braking to stop at the end as the robot's
    controller does (commanded speed ``min(v, sqrt(2 a d))`` at distance ``d`` from the end)."""
    v, a = max_speed, max_accel
    cruise = np.maximum(dist - radius, 0.0) / v
    accelerating = (v - np.minimum(speed, v)) ** 2 / (2 * a * v)  # time lost reaching full speed
    brake_dist = v * v / (2 * a)
    at_arrival = np.sqrt(2 * a * np.minimum(radius, brake_dist))  # speed when it counts as arrived
    braking = np.where(radius < brake_dist, (v - at_arrival) / a - (brake_dist - radius) / v, 0.0)
    return cruise + accelerating + braking


def _fifo(servers: list[float], jobs: list[tuple[float, float]]) -> list[float]:
    """Start times of ``jobs`` ((ready time, duration), in queue order) at a station whose
    ``servers`` become free at the given times: each job takes the server that frees first."""
    servers, starts = sorted(servers), []
    for ready, duration in jobs:
        start = max(ready, servers.pop(0))
        starts.append(start)
        servers = sorted(servers + [start + duration])
    return starts


def _station(now: float, capacity: int, queue: list[int], served: np.ndarray, arriving: dict[int, float],
             timer_end: np.ndarray, duration: np.ndarray) -> dict[int, float]:
    """When each robot waiting at or on its way to one depot or charger is served: its ``queue``
    (of which the first ``capacity`` robots, those ``served`` ((n,) bool), are in service until
    their timers end), then the ``arriving`` robots (robot -> arrival time) in order of arrival;
    ``duration``: (n,) each robot's service time (s)."""
    in_service = [r for r in queue[:capacity] if served[r]]
    servers = [float(timer_end[r]) for r in in_service] + [now] * (capacity - len(in_service))
    waiting = [r for r in queue if r not in in_service] + sorted(arriving, key=lambda r: (arriving[r], r))
    ready = [arriving.get(r, now) for r in waiting]
    return dict(zip(waiting, _fifo(servers, list(zip(ready, duration[waiting].tolist())))))


def free_times(site: Site) -> tuple[np.ndarray, np.ndarray]:
    """``(free_at, free_pos)``: for every robot of ``site``, the simulated time (s) when it is next
    free to take a task (now for a deciding robot; when its errand or its wait ends for a busy one;
    inf for a down one) and where it will be then ((n, 2) m: the placing pose of the block it
    fetches, carries or places, its charger, or where it is: :meth:`SiteLayout.errand_ends`)."""
    st, cfg, lay, now = site.state, site.cfg, site.layout, site.time
    status = st.status
    v, a = st.max_speed, st.max_accel
    speed = np.linalg.norm(st.vel, axis=1)
    to_waypoint = np.linalg.norm(st.waypoint - st.pos, axis=1)
    drive = now + leg_time(to_waypoint + st.waypoint_rest, speed, v, a, st.goal_radius)  # arrival of a moving robot
    pose = np.maximum(st.pose, 0)
    task = np.maximum(st.task, 0)
    placing = cfg.task.place_time + site.scenario.block_z[task] * cfg.task.lift_time_per_layer
    # the carry sets out from where a robot stopped at its depot (for one on its way: where it will
    # stop, the arrival radius short of the depot on the side it comes from)
    comes_from = np.where(st.has_more[:, None], st.waypoint, st.pos) - st.goal
    away = np.maximum(np.linalg.norm(comes_from, axis=1), 1e-9)
    stop = st.goal + (st.goal_radius / away)[:, None] * comes_from
    depart = np.where((status == Status.TO_DEPOT)[:, None], stop, st.pos)
    carry_dist = np.diagonal(lay.path_lengths(depart, lay.poses[pose]))
    carry = leg_time(carry_dist, 0.0, v, a, 2 * cfg.physics.arrive_radius)
    charging = (st.battery_capacity - st.battery) / (cfg.site.charge_power - cfg.energy.idle_power)

    free_at = np.where(DOWN[status], np.inf, now)
    timed = _TIMED[status]
    free_at[timed] = st.timer_end[timed]
    picked = status == Status.PICKING
    free_at[picked] = st.timer_end[picked] + carry[picked] + placing[picked]
    carrying = status == Status.TO_SITE
    free_at[carrying] = drive[carrying] + placing[carrying]
    stations = (  # queues, where each robot is served, driving there, in service, capacity, service time, then
        (site.depot_queue, st.depot, Status.TO_DEPOT, picked, cfg.site.depot_capacity,
         np.full(site.n, cfg.task.pick_time), carry + placing),
        (site.charger_queue, st.charger, Status.TO_CHARGER, status == Status.CHARGING, cfg.site.charger_capacity,
         charging, np.zeros(site.n)),
    )
    for queues, at, driving, served, capacity, duration, then in stations:
        for s, queue in enumerate(queues):
            coming = np.flatnonzero((status == driving) & (at == s))
            if queue or coming.size:
                arriving = {int(r): float(drive[r]) for r in coming}
                for r, start in _station(now, capacity, queue, served, arriving, st.timer_end, duration).items():
                    free_at[r] = start + duration[r] + then[r]

    return free_at, lay.errand_ends(status, st.pose, st.charger, st.pos)
