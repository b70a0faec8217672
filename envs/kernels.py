"""Compiled (numba) kernels of the lock-step physics pass over the (B, N) robot arrays.

Every substep runs the kernels below in their order, pymunk's step among them
(:func:`~arl.envs.bodies.step_worlds`, through pymunk's C functions); between them come the
per-site Python callbacks of the rare events (passed waypoints, depleted batteries, arrivals, due
timers). :func:`substep` chains them, substep after substep, from a given stage up to the next
event that needs Python: :func:`arl.envs.physics.advance` calls it once per kind of event raised,
and once at the start (a numba call costs about 0.1 µs per argument). The kernels visit only
the live sites, those not yet at their epoch (about a fifth of a B=64 batch in the average
substep). Each kernel is a plain loop over sites and robots and does, robot by robot, the
arithmetic of the numpy formulation it replaced, in the same order, so trajectories stay
bit-identical. Flags for the callbacks come back in preallocated boolean arrays, and a kernel
returns whether any is set.
"""

from __future__ import annotations

import math

import numpy as np

from .bodies import step_worlds
from .codes import DOWN, MOVING, PHASE, UP, Status
from .jit import njit

EPS = 1e-9
MIN_SUBSTEP = 0.1  # shortest physics substep, as a share of physics.dt
STALL_SPEED = 0.2  # below this share of the commanded speed a moving robot counts as stalled
STALL_TIME = 1.0  # stalled this long (s) -> side-step for SIDESTEP_TIME
SIDESTEP_TIME = 1.0
SIDESTEP_ANGLE = math.radians(60)
POSE_STALL_TIME = 2.0  # stalled this long near its pose, a robot places from where it is
POSE_NEAR = 1.2  # (m)
ERRAND_TIMEOUT = 30.0  # stalled this long (s) on one errand, a robot gives it up
WAYPOINT_RADIUS = 0.3  # intermediate waypoints count as passed within this distance (m)

_COS_SIDE = float(np.cos(np.array([SIDESTEP_ANGLE]))[0])
_SIN_SIDE = float(np.sin(np.array([SIDESTEP_ANGLE]))[0])
_IDLE = int(Status.IDLE)
_TO_SITE = int(Status.TO_SITE)
_CHARGING = int(Status.CHARGING)

# stages of a substep at which :func:`substep` starts, in their order
PLAN, COMMAND, ACCRUE, ARRIVALS, DUE = range(5)
# what :func:`substep` stopped for
DONE, PASSED, DYING, ARRIVED, TIMERS = range(-1, -6, -1)


@njit
def plan(status, clock, t_end, placed, n_blocks, time_limit, timer_end, next_fault, next_delivery, next_broadcast, dt, live,
         counts, h, stepped, moving, order, passed, dying, arrived, give_up, stuck, due):
    """Drop the sites that reached their epoch from the live sites ``live[:counts[1]]`` (ascending),
    clearing their flags; for the rest pick the substep ``h``: ``dt`` (capped at the time limit)
    while a robot moves, else a jump to the next timer, fault, delivery or broadcast. ``stepped`` marks sites
    whose pymunk world steps, ``moving`` their moving robots; ``counts[0]`` becomes how many sites
    step (their indices lead ``order``). Returns whether any site is still live."""
    n_live = 0
    n_stepped = 0
    for i in range(counts[1]):
        b = live[i]
        stepped[b] = False
        moving[b, :] = False
        h[b] = 0.0
        idle = False
        for r in range(status.shape[1]):
            idle |= status[b, r] == _IDLE
        if idle or not (clock[b] < t_end[b] - EPS) or placed[b] >= n_blocks:
            passed[b, :] = False
            dying[b, :] = False
            arrived[b, :] = False
            give_up[b, :] = False
            stuck[b, :] = False
            due[b] = 0
            continue
        live[n_live] = b
        n_live += 1
        in_motion = False
        for r in range(status.shape[1]):
            if MOVING[status[b, r]]:
                in_motion = True
        if in_motion:
            h[b] = min(dt, time_limit[b] - clock[b])
            if h[b] >= MIN_SUBSTEP * dt:
                stepped[b] = True
                order[n_stepped] = b
                n_stepped += 1
                for r in range(status.shape[1]):
                    moving[b, r] = MOVING[status[b, r]]
        else:
            nxt = min(min(min(timer_end[b].min(), next_fault[b]), next_delivery[b]), next_broadcast[b])
            h[b] = max(min(nxt, t_end[b]) - clock[b], 0.0)
    counts[0] = n_stepped
    counts[1] = n_live
    return n_live > 0


@njit
def passed_waypoints(live, n_live, moving, has_more, waypoint, pos, passed):
    """Moving robots within ``WAYPOINT_RADIUS`` of an intermediate waypoint; returns whether any."""
    found = False
    for b in live[:n_live]:
        for r in range(moving.shape[1]):
            passed[b, r] = False
            if moving[b, r] and has_more[b, r]:
                dx, dy = waypoint[b, r, 0] - pos[b, r, 0], waypoint[b, r, 1] - pos[b, r, 1]
                if math.sqrt(dx * dx + dy * dy) < WAYPOINT_RADIUS:
                    passed[b, r] = True
                    found = True
    return found


@njit
def command(live, n_live, moving, waypoint, pos, vel, waypoint_rest, clock, sidestep_until, side_sign, h, v_max, a_max,
            cmd, speed, prev2):
    """Commanded velocities toward each moving robot's waypoint within its speed and acceleration
    limits (``v_max``, ``a_max``: (B, N)), slowing to stop at the goal (rotated while side-stepping); also the target speed and
    the speed^2 before the substep. Robots that do not move get zeros."""
    for b in live[:n_live]:
        for r in range(moving.shape[1]):
            vx, vy = vel[b, r, 0], vel[b, r, 1]
            prev2[b, r] = vx * vx + vy * vy
            if not moving[b, r]:
                cmd[b, r, 0] = 0.0
                cmd[b, r, 1] = 0.0
                speed[b, r] = 0.0
                continue
            dx, dy = waypoint[b, r, 0] - pos[b, r, 0], waypoint[b, r, 1] - pos[b, r, 1]
            dist = math.sqrt(dx * dx + dy * dy)
            ux, uy = dx / max(dist, EPS), dy / max(dist, EPS)
            if clock[b] < sidestep_until[b, r]:
                s = side_sign[b, r] * _SIN_SIDE
                ux, uy = _COS_SIDE * ux - s * uy, s * ux + _COS_SIDE * uy
            sp = min(v_max[b, r], math.sqrt(2 * a_max[b, r] * (dist + waypoint_rest[b, r])))
            speed[b, r] = sp
            dvx, dvy = ux * sp - vx, uy * sp - vy
            step = min(1.0, a_max[b, r] * h[b] / max(math.sqrt(dvx * dvx + dvy * dvy), EPS))
            cmd[b, r, 0] = vx + dvx * step
            cmd[b, r, 1] = vy + dvy * step


@njit
def accrue(live, n_live, status, h, stepped, moving, cmd, prev2, mass, energy, battery, phase_time, idle_power,
           charge_power, capacity, rolling_coeff, gravity, drive_efficiency, dying):
    """Idle power, drive energy (rolling resistance at the commanded speed plus any gain in kinetic
    energy, with the carried mass, through the robot's drive efficiency), charging and phase clocks
    over each live site's ``h`` seconds; batteries are kept within [0, capacity] (``capacity``
    and ``drive_efficiency``: (B, N)). ``dying`` marks
    robots whose battery ran out; returns whether any."""
    found = False
    for b in live[:n_live]:
        dying[b, :] = False
        hb = h[b]
        for r in range(status.shape[1]):
            st = status[b, r]
            if UP[st] != 0.0:
                idle = idle_power * hb
                energy[b, r, 1] += idle
                battery[b, r] -= idle
            if stepped[b] and moving[b, r]:
                c2 = cmd[b, r, 0] * cmd[b, r, 0] + cmd[b, r, 1] * cmd[b, r, 1]
                rolling = rolling_coeff * gravity * hb * math.sqrt(c2)
                kinetic = max(0.5 * (c2 - prev2[b, r]), 0.0)
                motion = mass[b, r] * (rolling + kinetic) / drive_efficiency[b, r]
                energy[b, r, 0] += motion
                battery[b, r] -= motion
            if st == _CHARGING:
                battery[b, r] += charge_power * hb
            for p in range(3):
                if PHASE[st, p] != 0.0:
                    phase_time[b, r, p] += hb
            battery[b, r] = min(max(battery[b, r], 0.0), capacity[b, r])
            dying[b, r] = battery[b, r] <= 0.0 and not DOWN[st]
            found |= dying[b, r]
    return found


@njit
def stalls_and_arrivals(live, n_live, status, h, stepped, moving, speed, vel, pos, goal, goal_radius, task, block_xy, reach,
                        clock, stall_time, pose_stall, errand_stall, sidestep_until, arrived, give_up, stuck):
    """Stall timers of moving robots that barely move (stalled for ``STALL_TIME`` s, a robot
    side-steps for ``SIDESTEP_TIME`` s and is marked ``stuck``, so its route is checked); advance
    the clocks by ``h``; then mark robots that reached their goal (a placing robot also when
    stalled near its pose with the block in reach) and robots stalled on one errand for
    ``ERRAND_TIMEOUT`` s. Returns whether any robot was marked."""
    found = False
    for b in live[:n_live]:
        hb = h[b]
        for r in range(status.shape[1]):
            arrived[b, r] = False
            give_up[b, r] = False
            stuck[b, r] = False
            if not stepped[b]:
                continue
            vx, vy = vel[b, r, 0], vel[b, r, 1]
            limit = STALL_SPEED * max(speed[b, r], 0.25)
            if moving[b, r] and vx * vx + vy * vy < limit * limit:
                stall_time[b, r] += hb
                pose_stall[b, r] += hb
                errand_stall[b, r] += hb
            else:
                stall_time[b, r] = 0.0
                pose_stall[b, r] = 0.0
            if stall_time[b, r] > STALL_TIME:
                sidestep_until[b, r] = clock[b] + SIDESTEP_TIME
                stall_time[b, r] = 0.0
                stuck[b, r] = True
                found = True
        clock[b] += hb
        if not stepped[b]:
            continue
        for r in range(status.shape[1]):
            st = status[b, r]
            if not (moving[b, r] and MOVING[st]):
                continue
            gx, gy = goal[b, r, 0] - pos[b, r, 0], goal[b, r, 1] - pos[b, r, 1]
            goal_dist = math.sqrt(gx * gx + gy * gy)
            here = goal_dist <= goal_radius[b, r]
            if st == _TO_SITE:
                here |= pose_stall[b, r] >= POSE_STALL_TIME and goal_dist <= POSE_NEAR
                if here:
                    t = max(task[b, r], 0)
                    ax, ay = block_xy[t, 0] - pos[b, r, 0], block_xy[t, 1] - pos[b, r, 1]
                    here = math.sqrt(ax * ax + ay * ay) <= reach
            arrived[b, r] = here
            give_up[b, r] = not here and errand_stall[b, r] > ERRAND_TIMEOUT
            found |= here or give_up[b, r]
    return found


# what is due at a site, as bits of ``due_sites``' codes
DUE_FAULT, DUE_BROADCAST, DUE_TIMER, DUE_DELIVERY = 1, 2, 4, 8


@njit
def due_sites(live, n_live, clock, timer_end, next_fault, next_delivery, next_broadcast, due):
    """Live sites with a timer, fault, delivery or broadcast due now: ``due[b]`` is the sum of the
    ``DUE_*`` bits of what is due at site ``b``; returns whether any."""
    found = False
    for b in live[:n_live]:
        due[b] = 0
        now = clock[b] + EPS
        if next_fault[b] <= now:
            due[b] |= DUE_FAULT
        if next_delivery[b] <= now:
            due[b] |= DUE_DELIVERY
        if next_broadcast[b] <= now:
            due[b] |= DUE_BROADCAST
        for r in range(timer_end.shape[1]):
            if timer_end[b, r] <= now:
                due[b] |= DUE_TIMER
                break
        found |= due[b] != 0
    return found

@njit
def substep(stage, counts, index, status, clock, times, placed, n_blocks, time_limit, timer_end, next_fault,
            next_delivery, next_broadcast, params, stepped, flags, has_more, waypoint, pos, vel, waypoint_rest, sidestep_until,
            side_sign, v_max, a_max, cmd, speeds, mass, energy, battery, phase_time, capacity, drive_efficiency,
            goal, goal_radius, task, block_xy, stall_time, pose_stall, errand_stall, space, robot_of, n_native,
            commands, state, num, data, fns, timespec, seconds):
    """Run the kernels from ``stage`` on, substep after substep, stepping the pymunk worlds of the
    sites in motion (:func:`~arl.envs.bodies.step_worlds`, whose world arguments come last), until
    Python is needed: return ``PASSED``, ``DYING``, ``ARRIVED`` or ``TIMERS`` when the kernel of
    that name flagged robots or sites (resume at the next stage), or ``DONE``. Only the live sites
    ``live[:counts[1]]`` (ascending) take part; ``counts[0]`` keeps the count of the substep under
    way between calls. Flags of sites that are not live stay clear. The kernels' arrays come
    stacked, each call's arguments cost time: ``index`` is (order, due, live), ``times`` (t_end,
    h), ``flags`` (moving, passed, dying, arrived, give_up, stuck), ``speeds`` (speed, prev2) and
    ``params`` (dt, idle_power, charge_power, rolling_coeff, gravity, reach)."""
    order, due, live = index[0], index[1], index[2]
    t_end, h = times[0], times[1]
    moving, passed, dying, arrived, give_up, stuck = flags[0], flags[1], flags[2], flags[3], flags[4], flags[5]
    speed, prev2 = speeds[0], speeds[1]
    dt, idle_power, charge_power, rolling_coeff, gravity, reach = (params[0], params[1], params[2], params[3],
                                                                   params[4], params[5])
    while True:
        if stage == PLAN:
            if not plan(status, clock, t_end, placed, n_blocks, time_limit, timer_end, next_fault, next_delivery,
                        next_broadcast, dt, live, counts, h, stepped, moving, order, passed, dying, arrived, give_up, stuck, due):
                return DONE
            stage = COMMAND
            if passed_waypoints(live, counts[1], moving, has_more, waypoint, pos, passed):
                return PASSED
        if stage == COMMAND:
            command(live, counts[1], moving, waypoint, pos, vel, waypoint_rest, clock, sidestep_until, side_sign, h,
                    v_max, a_max, cmd, speed, prev2)
            if counts[0]:
                step_worlds(order, counts[0], h, cmd, pos, vel, space, robot_of, n_native, commands, state, num, data,
                            fns, timespec, seconds)
            stage = ACCRUE
        if stage == ACCRUE:
            stage = ARRIVALS
            if accrue(live, counts[1], status, h, stepped, moving, cmd, prev2, mass, energy, battery, phase_time,
                      idle_power, charge_power, capacity, rolling_coeff, gravity, drive_efficiency, dying):
                return DYING
        if stage == ARRIVALS:
            stage = DUE
            if stalls_and_arrivals(live, counts[1], status, h, stepped, moving, speed, vel, pos, goal, goal_radius,
                                   task, block_xy, reach, clock, stall_time, pose_stall, errand_stall,
                                   sidestep_until, arrived, give_up, stuck):
                return ARRIVED
        stage = PLAN
        if due_sites(live, counts[1], clock, timer_end, next_fault, next_delivery, next_broadcast, due):
            return TIMERS
