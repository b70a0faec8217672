"""Lock-step physics of B sites between decision epochs, vectorized over a :class:`SiteStore`.

Every site advances exactly as it would alone: until one of its robots needs a decision,
``physics.max_interval`` has passed (a soft end: a substep may overrun it), its structure is
complete or its time limit is hit. The sites advance together, one substep at a time, each with
its own clock; a site that has reached its epoch stops while the others go on. The velocity
controller, energy, stall and arrival tests run as one numpy pass over the (B, N) robot arrays;
only pymunk's step and the rare discrete events (a waypoint passed, an arrival, a due timer, a
depleted battery) call into the individual :class:`~arl.envs.site.Site`.

In a substep a site with a moving robot steps its pymunk world by ``physics.dt`` (never by a sliver
under ``_MIN_SUBSTEP * dt``: pymunk's overlap correction scales with 1/h); a site where nothing
moves jumps straight to its next timer, fault or broadcast.
"""

from __future__ import annotations

import math

import numpy as np

from .codes import DOWN, MOVING, PHASE, UP, Status
from .store import SiteStore

EPS = 1e-9
_MIN_SUBSTEP = 0.1  # shortest physics substep, as a share of physics.dt
_STALL_SPEED = 0.2  # below this share of the commanded speed a moving robot counts as stalled
_STALL_TIME = 1.0  # stalled this long (s) -> side-step for _SIDESTEP_TIME
_SIDESTEP_TIME = 1.0
_SIDESTEP_ANGLE = math.radians(60)
_POSE_STALL_TIME = 2.0  # stalled this long near its pose, a robot places from where it is
_POSE_NEAR = 1.2  # (m)
ERRAND_TIMEOUT = 30.0  # stalled this long (s) on one errand, a robot gives it up
_WAYPOINT_RADIUS = 0.3  # intermediate waypoints count as passed within this distance (m)


def advance(store: SiteStore, rows: np.ndarray) -> None:
    """Advance the sites at ``rows`` of ``store`` to their next decision epochs."""
    cfg = store.cfg
    dt = cfg.physics.dt
    limit = store.time_limit
    clock = store.clock
    n_blocks = store.structure.n_blocks
    t_end = np.minimum(clock + cfg.physics.max_interval, limit)
    active = np.zeros(store.n_sites, dtype=bool)
    active[rows] = True
    active &= (clock < t_end - EPS) & (store.placed < n_blocks)
    while active.any():
        moving = MOVING[store.status] & active[:, None]
        in_motion = moving.any(axis=1)
        h = np.where(in_motion, np.minimum(dt, limit - clock), 0.0)
        still = active & ~in_motion
        if still.any():
            nxt = np.minimum(np.minimum(store.timer_end.min(axis=1), store.next_fault), store.next_broadcast)
            h = np.where(still, np.maximum(np.minimum(nxt, t_end) - clock, 0.0), h)
        stepped = in_motion & (h >= _MIN_SUBSTEP * dt)
        if stepped.any():
            moving &= stepped[:, None]
            cmd, speed, prev2 = _command(store, moving, h)
            for b in np.flatnonzero(stepped):
                store.sites[b].physics_step(cmd[b], float(h[b]))
            _accrue(store, h, _motion_energy(store, cmd, prev2, h, moving))
            _update_stalls(store, stepped, moving, speed, h)
        else:
            _accrue(store, h, None)
        clock += h
        if stepped.any():
            _check_arrivals(store, moving & MOVING[store.status])
        due = (store.timer_end <= (clock + EPS)[:, None]).any(axis=1)
        due |= (store.next_fault <= clock + EPS) | (store.next_broadcast <= clock + EPS)
        for b in np.flatnonzero(due & active):
            store.sites[b].process_timers()
        active &= ~(store.status == Status.IDLE).any(axis=1) & (clock < t_end - EPS) & (store.placed < n_blocks)


def _norm(v: np.ndarray) -> np.ndarray:
    return np.sqrt((v * v).sum(axis=-1))


def _command(store: SiteStore, moving: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Commanded velocities (B, N, 2) toward each moving robot's waypoint within the speed and
    acceleration limits, slowing to stop at the goal; also the target speed and the speed^2 before."""
    robot = store.cfg.robot
    v_max, a_max = robot.max_speed, robot.max_accel
    delta = store.waypoint - store.pos
    dist = _norm(delta)
    passed = moving & store.has_more & (dist < _WAYPOINT_RADIUS)
    if passed.any():
        for b, r in zip(*np.nonzero(passed)):
            store.sites[b].next_waypoint(int(r))
        delta = store.waypoint - store.pos
        dist = _norm(delta)
    direction = delta / np.maximum(dist, EPS)[..., None]
    side = store.clock[:, None] < store.sidestep_until
    if side.any():
        ang = side * store.side_sign * _SIDESTEP_ANGLE
        c, s = np.cos(ang), np.sin(ang)
        dx, dy = direction[..., 0].copy(), direction[..., 1]
        direction = np.stack([c * dx - s * dy, s * dx + c * dy], axis=-1)
    speed = np.minimum(v_max, np.sqrt(2 * a_max * (dist + store.waypoint_rest))) * moving
    vel = store.vel
    dv = direction * speed[..., None] - vel
    step = np.minimum(1.0, a_max * h[:, None] / np.maximum(_norm(dv), EPS))
    cmd = (vel + dv * step[..., None]) * moving[..., None]
    return cmd, speed, (vel * vel).sum(axis=-1)


def _motion_energy(store: SiteStore, cmd: np.ndarray, prev2: np.ndarray, h: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """Drive energy (J) of a substep: rolling resistance at the commanded speed plus any gain in
    kinetic energy, with the carried mass, through the drive efficiency."""
    e = store.cfg.energy
    cmd2 = (cmd * cmd).sum(axis=-1)
    rolling = e.rolling_coeff * e.gravity * h[:, None] * np.sqrt(cmd2)
    kinetic = np.maximum(0.5 * (cmd2 - prev2), 0.0)
    return store.mass * (rolling + kinetic) * moving / e.drive_efficiency


def _accrue(store: SiteStore, h: np.ndarray, motion: np.ndarray | None) -> None:
    """Idle power, motion energy, charging and time bookkeeping over each site's ``h`` seconds;
    batteries are kept within [0, capacity] and a robot whose battery ran out is dead."""
    cfg = store.cfg
    status = store.status
    hh = h[:, None]
    idle = UP[status] * (cfg.energy.idle_power * hh)
    store.energy[..., 1] += idle
    store.battery -= idle
    if motion is not None:
        store.energy[..., 0] += motion
        store.battery -= motion
    charging = status == Status.CHARGING
    store.battery += charging * (cfg.site.charge_power * hh)
    store.phase_time += PHASE[status] * hh[..., None]
    np.clip(store.battery, 0.0, cfg.robot.battery_capacity, out=store.battery)
    dying = (store.battery <= 0.0) & ~DOWN[status]
    if dying.any():
        for b in np.flatnonzero(dying.any(axis=1)):
            store.sites[b].check_battery()


def _update_stalls(store: SiteStore, stepped: np.ndarray, moving: np.ndarray, speed: np.ndarray, h: np.ndarray) -> None:
    """Stall timers of moving robots that barely move; a robot stalled for ``_STALL_TIME`` s
    side-steps for ``_SIDESTEP_TIME`` s."""
    actual2 = (store.vel * store.vel).sum(axis=-1)
    stalled = moving & (actual2 < (_STALL_SPEED * np.maximum(speed, 0.25)) ** 2)
    hh = h[:, None]
    rows = stepped[:, None]
    store.stall_time[...] = np.where(rows, (store.stall_time + hh) * stalled, store.stall_time)
    store.pose_stall[...] = np.where(rows, (store.pose_stall + hh) * stalled, store.pose_stall)
    store.errand_stall += hh * stalled
    start = rows & (store.stall_time > _STALL_TIME)
    if start.any():
        store.sidestep_until[start] = np.broadcast_to(store.clock[:, None] + _SIDESTEP_TIME, start.shape)[start]
        store.stall_time[start] = 0.0


def _check_arrivals(store: SiteStore, moving: np.ndarray) -> None:
    """Robots that reached their goal start their next phase; robots stalled on one errand for
    ``ERRAND_TIMEOUT`` s give it up (the task became impossible) and need a decision."""
    to_goal = store.goal - store.pos
    goal_dist = _norm(to_goal)
    arrived = moving & (goal_dist <= store.goal_radius)
    placing = moving & (store.status == Status.TO_SITE)
    arrived |= placing & (store.pose_stall >= _POSE_STALL_TIME) & (goal_dist <= _POSE_NEAR)
    if (arrived & placing).any():  # the arm must reach the block from where the robot stands
        gap = _norm(store.layout.block_xy[np.maximum(store.task, 0)] - store.pos)
        arrived &= ~placing | (gap <= store.cfg.robot.reach)
    give_up = moving & ~arrived & (store.errand_stall > ERRAND_TIMEOUT)
    for b in np.flatnonzero((arrived | give_up).any(axis=1)):
        store.sites[b].handle_arrivals(np.flatnonzero(arrived[b]), np.flatnonzero(give_up[b]))
