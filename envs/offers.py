"""Candidate tasks offered to deciding robots, for many sites in one compiled pass.

Each deciding robot gets K slots: the ``n_prio`` highest-priority open tasks (``decision.offer``:
``priority`` -> all K, ``eta`` -> none, ``mixed`` -> half), then the open tasks it would finish
soonest. Per slot: the task, the depot to fetch it from, its estimated completion time, whether
the robot's battery covers it (and the way to a charger afterwards), and how many working robots
are closer to it.

The estimates are scalar numba functions (:func:`estimate`, :func:`critical_energy`) that the
offer kernel, the mask kernel (:mod:`arl.envs.masks`) and :func:`task_estimates` share. Each does
the arithmetic of the numpy formulation it replaced, operation by operation, so offers stay
bit-identical; an offer pass costs tens of microseconds instead of about fifty numpy calls.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .codes import DOWN, BlockState, Status
from .jit import njit
from .layout import _path_lengths
from .store import SiteStore

_IDLE = int(Status.IDLE)
_OPEN = int(BlockState.OPEN)
# ``params`` of the kernels, in this order (from the scenario's config)
PICK, PLACE, LIFT_TIME, DEPOT_CAPACITY, ROLLING, GRAVITY, IDLE_POWER, RESERVE = range(8)


def offer_params(store: SiteStore) -> np.ndarray:
    """The config constants the estimates read, as the kernels take them (indices above)."""
    cfg = store.scenario.cfg
    task, e = cfg.task, cfg.energy
    return np.array([task.pick_time, task.place_time, task.lift_time_per_layer, cfg.site.depot_capacity,
                     e.rolling_coeff, e.gravity, e.idle_power, cfg.robot.battery_reserve], dtype=float)


@njit
def charger_energy(params, mass, efficiency, speed, dist):
    """Energy (J) for a robot of empty ``mass``, drive ``efficiency`` and top ``speed`` to drive
    ``dist`` metres unloaded at full speed, idle power included."""
    rolling = params[ROLLING] * mass * params[GRAVITY] * dist / efficiency
    return rolling + params[IDLE_POWER] * dist / speed


@njit
def critical_energy(params, b, r, pos, chargers, capacity, empty_mass, drive_efficiency, max_speed):
    """Battery level (J) below which robot ``r`` of site ``b`` must head for a charger: twice the
    reserve plus 1.5 times the energy to reach the nearest charger from where it is."""
    d = np.inf
    for c in range(len(chargers)):
        dx, dy = pos[b, r, 0] - chargers[c, 0], pos[b, r, 1] - chargers[c, 1]
        d = min(d, math.sqrt(dx * dx + dy * dy))
    home = charger_energy(params, empty_mass[b, r], drive_efficiency[b, r], max_speed[b, r], d)
    return 2 * params[RESERVE] * capacity[b, r] + 1.5 * home


@njit
def estimate(params, b, r, t, dist, depot_load, depot_stock, carry_dist, block_z, max_speed, max_accel):
    """(estimated completion time (s), best depot) of robot ``r`` of site ``b`` doing block ``t``,
    ``dist`` being its path lengths to the depots: among the depots with a block in stock that no
    assigned robot will pick, the one that minimises the drive there, the queue and the carry, with
    two accelerating and braking losses and the handling times; inf when no depot has one."""
    speed = max_speed[b, r]
    depot, best = 0, np.inf
    for d in range(len(dist)):
        if depot_stock[b, d] <= depot_load[b, d]:
            continue
        wait = depot_load[b, d] * params[PICK] / params[DEPOT_CAPACITY]
        total = (dist[d] + carry_dist[d, t]) / speed + wait
        if total < best:
            depot, best = d, total
    handling = params[PICK] + params[PLACE] + block_z[t] * params[LIFT_TIME]
    accel_penalty = speed / max_accel[b, r]  # two legs, each loses v/(2a) accelerating and v/(2a) braking
    return best + handling + 2 * accel_penalty, depot


@njit
def energy_need(params, b, r, t, depot, eta, dist, carry_dist, best_pose, pose_charger_dist, max_speed, empty_mass,
                drive_efficiency, block_mass, lift_energy, capacity):
    """Energy (J) robot ``r`` of site ``b`` needs for block ``t`` fetched from ``depot``: driving
    there and carrying it (rolling resistance and the kinetic energy of both legs, through its
    drive efficiency), lifting it, idling for ``eta``, the way from its pose to the nearest
    charger, and the reserve."""
    speed, m, eff, mb = max_speed[b, r], empty_mass[b, r], drive_efficiency[b, r], block_mass[b, t]
    roll = params[ROLLING] * params[GRAVITY] * (m * dist[depot] + (m + mb) * carry_dist[depot, t]) / eff
    kinetic = (m + (m + mb)) * speed * speed / 2 / eff
    home = charger_energy(params, m, eff, speed, pose_charger_dist[best_pose[depot, t]])
    need = roll + kinetic + lift_energy[b, t] + params[IDLE_POWER] * eta + home
    return need + params[RESERVE] * capacity[b, r]


@njit
def _offers(rows, k, n_prio, params, hx, hy, depots, chargers, carry_dist, best_pose, pose_charger_dist, block_z,
            block_xy, status, block_state, pos, battery, depot_load, depot_stock, max_speed, max_accel, capacity, payload_limit,
            drive_efficiency, empty_mass, block_mass, lift_energy, offers, offer_depot, offer_eta, offer_valid,
            offer_contention):
    """Clear the slots of every robot of the sites at ``rows`` and fill those of their deciding
    robots. The slots take the first ``k`` of the open blocks of any site at ``rows`` that has a
    deciding robot (in block order), stably sorted by key: -inf for a robot's ``n_prio`` first open
    blocks it can lift, its estimate for its other ones, inf for the rest; a robot gets as many
    filled slots as it has open blocks it can lift that a depot has in stock, at most ``k``."""
    n_robots, n_blocks = status.shape[1], block_state.shape[1]
    offered = np.zeros(n_blocks, dtype=np.bool_)
    for b in rows:
        offers[b] = -1
        offer_depot[b] = -1
        offer_eta[b] = 0.0
        offer_valid[b] = False
        offer_contention[b] = 0.0
        deciding = False
        for r in range(n_robots):
            deciding |= status[b, r] == _IDLE
        if deciding:
            for t in range(n_blocks):
                offered[t] |= block_state[b, t] == _OPEN
    tasks = np.flatnonzero(offered)
    n_tasks = len(tasks)
    m = min(k, n_tasks)
    key = np.empty(n_tasks)
    eta = np.empty(n_tasks)
    depot = np.empty(n_tasks, dtype=np.int64)
    taken = np.empty(n_tasks, dtype=np.bool_)
    for b in rows:
        for r in range(n_robots):
            if status[b, r] != _IDLE:
                continue
            dist = _path_lengths(pos[b, r : r + 1], depots, hx, hy)[0]
            n_open = 0
            for i in range(n_tasks):
                t = tasks[i]
                eta[i], depot[i] = estimate(params, b, r, t, dist, depot_load, depot_stock, carry_dist, block_z,
                                            max_speed, max_accel)
                if block_state[b, t] == _OPEN and block_mass[b, t] <= payload_limit[b, r] and eta[i] < np.inf:
                    key[i] = -np.inf if n_open < n_prio else eta[i]
                    n_open += 1
                else:
                    key[i] = np.inf
                taken[i] = False
            if n_open == 0:
                continue
            covered = battery[b, r] >= critical_energy(params, b, r, pos, chargers, capacity, empty_mass,
                                                       drive_efficiency, max_speed)
            for j in range(min(m, n_open)):
                best = -1
                for i in range(n_tasks):  # the earliest smallest key left: a stable sort's j-th entry
                    if not taken[i] and (best < 0 or key[i] < key[best]):
                        best = i
                taken[best] = True
                t = tasks[best]
                offers[b, r, j] = t
                offer_depot[b, r, j] = depot[best]
                offer_eta[b, r, j] = eta[best]
                need = energy_need(params, b, r, t, depot[best], eta[best], dist, carry_dist, best_pose,
                                   pose_charger_dist, max_speed, empty_mass, drive_efficiency, block_mass,
                                   lift_energy, capacity)
                offer_valid[b, r, j] = need <= battery[b, r] and covered
                ox, oy = pos[b, r, 0] - block_xy[t, 0], pos[b, r, 1] - block_xy[t, 1]
                own = math.sqrt(ox * ox + oy * oy)
                closer = 0
                for q in range(n_robots):
                    dx, dy = pos[b, q, 0] - block_xy[t, 0], pos[b, q, 1] - block_xy[t, 1]
                    closer += math.sqrt(dx * dx + dy * dy) < own and not DOWN[status[b, q]]
                offer_contention[b, r, j] = closer


def compute_offers(store: SiteStore, rows: Sequence[int] | np.ndarray) -> None:
    """Fill the K candidate slots of every deciding robot of the sites at ``rows`` (all other
    robots get empty slots)."""
    sc = store.scenario
    cfg, lay = sc.cfg, sc.layout
    k = cfg.decision.n_candidates
    n_prio = {"priority": k, "eta": 0, "mixed": (k + 1) // 2}[cfg.decision.offer]
    _offers(np.asarray(rows, dtype=np.int64), k, n_prio, offer_params(store), *lay.keepout, lay.depots, lay.chargers,
            lay.carry_dist, lay.best_pose, lay.pose_charger_dist, sc.block_z, lay.block_xy, store.status,
            store.block_state, store.pos, store.battery, store.depot_load, store.depot_stock, store.max_speed, store.max_accel,
            store.battery_capacity, store.payload_limit, store.drive_efficiency, store.empty_mass, store.block_mass,
            store.lift_energy, store.offers, store.offer_depot, store.offer_eta, store.offer_valid,
            store.offer_contention)


@njit
def _estimates(params, sites, robots, tasks, hx, hy, depots, depot_load, depot_stock, carry_dist, best_pose, pose_charger_dist,
               block_z, start, max_speed, max_accel, capacity, drive_efficiency, empty_mass, block_mass, lift_energy):
    eta = np.empty((len(sites), len(tasks)))
    depot = np.empty((len(sites), len(tasks)), dtype=np.int64)
    need = np.empty((len(sites), len(tasks)))
    for i in range(len(sites)):
        b, r = sites[i], robots[i]
        dist = _path_lengths(start[i : i + 1], depots, hx, hy)[0]
        for j in range(len(tasks)):
            eta[i, j], depot[i, j] = estimate(params, b, r, tasks[j], dist, depot_load, depot_stock, carry_dist, block_z,
                                              max_speed, max_accel)
            need[i, j] = energy_need(params, b, r, tasks[j], depot[i, j], eta[i, j], dist, carry_dist, best_pose,
                                     pose_charger_dist, max_speed, empty_mass, drive_efficiency, block_mass,
                                     lift_energy, capacity)
    return eta, depot, need


# the store fields task_estimates reads (a planner's snapshot of one site copies these)
ESTIMATE_INPUTS = ("pos", "depot_load", "depot_stock", "max_speed", "max_accel", "battery_capacity", "drive_efficiency", "empty_mass",
                   "block_mass", "lift_energy")


def task_estimates(store: SiteStore, sites: np.ndarray, robots: np.ndarray, tasks: np.ndarray,
                   start: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, T) estimated completion time (s), best depot, and energy needed (J, incl. the way to a
    charger and the reserve) for robot ``robots[i]`` of site ``sites[i]`` doing each of ``tasks``,
    with that robot's speed, acceleration, mass and efficiency and each block's mass: the figures
    its offers carry. ``start`` (M, 2) sets where each robot sets out from (default: where it is),
    so planners can chain tasks from the pose where an earlier one ends."""
    sc = store.scenario
    lay = sc.layout
    as_int = lambda x: np.asarray(x, dtype=np.int64).reshape(-1)  # noqa: E731
    sites, robots = as_int(sites), as_int(robots)
    start = store.pos[sites, robots] if start is None else np.asarray(start, dtype=float).reshape(len(sites), 2)
    return _estimates(offer_params(store), sites, robots, as_int(tasks), *lay.keepout, lay.depots,
                      store.depot_load, store.depot_stock, lay.carry_dist, lay.best_pose, lay.pose_charger_dist, sc.block_z, start,
                      store.max_speed, store.max_accel, store.battery_capacity, store.drive_efficiency,
                      store.empty_mass, store.block_mass, store.lift_energy)
