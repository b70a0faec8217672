"""Candidate tasks offered to deciding robots, for many sites in one vectorized pass.

Each deciding robot gets K slots: the ``n_prio`` highest-priority open tasks (``decision.offer``:
``priority`` -> all K, ``eta`` -> none, ``mixed`` -> half), then the open tasks it would finish
soonest. Per slot: the task, the depot to fetch it from, its estimated completion time, whether
the robot's battery covers it (and the way to a charger afterwards), and how many working robots
are closer to it.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .codes import DOWN, BlockState, Status
from .store import SiteStore

Robots = np.ndarray | tuple[np.ndarray, np.ndarray]  # index into (B, n) arrays: site rows, or (sites, robots)


def charger_energy(store: SiteStore, robots: Robots, dist: np.ndarray) -> np.ndarray:
    """Energy (J) for the robots at ``robots`` to drive ``dist`` metres unloaded at full speed,
    idle power included (``dist`` broadcasts against ``store.battery[robots]``)."""
    e = store.scenario.cfg.energy
    rolling = e.rolling_coeff * store.empty_mass[robots] * e.gravity * dist / store.drive_efficiency[robots]
    return rolling + e.idle_power * dist / store.max_speed[robots]


def critical_energy(store: SiteStore, robots: Robots) -> np.ndarray:
    """Battery level (J) below which each robot at ``robots`` must head for a charger: twice the
    reserve plus 1.5 times the energy to reach the nearest one from where it is."""
    reserve = store.scenario.cfg.robot.battery_reserve
    pos = store.pos[robots]
    d = np.linalg.norm(pos[..., None, :] - store.scenario.layout.chargers, axis=-1).min(axis=-1)
    return 2 * reserve * store.battery_capacity[robots] + 1.5 * charger_energy(store, robots, d)


def task_estimates(store: SiteStore, sites: np.ndarray, robots: np.ndarray, tasks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, T) estimated completion time (s), best depot, and energy needed (J, incl. the way to a
    charger and the reserve) for robot ``robots[i]`` of site ``sites[i]`` doing each of ``tasks``,
    with that robot's speed, acceleration, mass and efficiency and each block's mass."""
    sc = store.scenario
    cfg, lay = sc.cfg, sc.layout
    speed = store.max_speed[sites, robots]  # (M,)
    v = speed[:, None, None]
    dist = lay.path_lengths(store.pos[sites, robots], lay.depots)  # (M, D)
    wait = store.depot_load[sites] * cfg.task.pick_time / cfg.site.depot_capacity  # (M, D)
    carry = lay.carry_dist[:, tasks]  # (D, T)
    accel_penalty = speed / store.max_accel[sites, robots]  # two legs, each loses v/(2a) accelerating and v/(2a) braking
    total = (dist[:, :, None] + carry[None]) / v + wait[:, :, None]
    depot = total.argmin(axis=1)  # (M, T)
    pick = lambda x: np.take_along_axis(x, depot[:, None, :], axis=1)[:, 0]  # noqa: E731
    z = sc.block_z[tasks]
    handling = cfg.task.pick_time + cfg.task.place_time + z * cfg.task.lift_time_per_layer
    eta = pick(total) + handling + 2 * accel_penalty[:, None]
    e = cfg.energy
    each = (sites[:, None], robots[:, None])  # (M, 1): robot parameters against (M, T)
    g, m, eff = e.gravity, store.empty_mass[each], store.drive_efficiency[each]
    mb = store.block_mass[sites[:, None], tasks[None, :]]  # (M, T)
    to_depot = np.take_along_axis(dist, depot, axis=1)
    roll = e.rolling_coeff * g * (m * to_depot + (m + mb) * pick(np.broadcast_to(carry, total.shape))) / eff
    kinetic = (m + (m + mb)) * speed[:, None] * speed[:, None] / 2 / eff
    lift = store.lift_energy[sites[:, None], tasks[None, :]]
    pose = lay.best_pose[depot, tasks]
    home = charger_energy(store, each, lay.pose_charger_dist[pose])
    need = roll + kinetic + lift + e.idle_power * eta + home + cfg.robot.battery_reserve * store.battery_capacity[each]
    return eta, depot, need


def compute_offers(store: SiteStore, rows: Sequence[int] | np.ndarray) -> None:
    """Fill the K candidate slots of every deciding robot of the sites at ``rows`` (all other
    robots get empty slots)."""
    rows = np.asarray(rows, dtype=np.int64)
    cfg = store.scenario.cfg
    k = cfg.decision.n_candidates
    store.offers[rows] = -1
    store.offer_depot[rows] = -1
    store.offer_eta[rows] = 0.0
    store.offer_valid[rows] = False
    store.offer_contention[rows] = 0.0
    open_ = store.block_state[rows] == BlockState.OPEN  # (R, n_blocks)
    pairs = (store.status[rows] == Status.IDLE) & open_.any(axis=1)[:, None]
    which, robots = np.nonzero(pairs)
    if not which.size:
        return
    sites = rows[which]
    tasks = np.flatnonzero(open_[which].any(axis=0))  # open somewhere: in priority order
    liftable = store.block_mass[sites][:, tasks] <= store.payload_limit[sites, robots][:, None]
    is_open = open_[which][:, tasks] & liftable  # (M, T): open there and light enough for the robot
    n_prio = {"priority": k, "eta": 0, "mixed": (k + 1) // 2}[cfg.decision.offer]
    eta, depot, need = task_estimates(store, sites, robots, tasks)
    rank = np.cumsum(is_open, axis=1) - is_open
    key = np.where(is_open, np.where(rank < n_prio, -np.inf, eta), np.inf)
    sel = np.argsort(key, axis=1, kind="stable")[:, :k]  # (M, m)
    m = sel.shape[1]
    slot = np.arange(m) < np.minimum(k, is_open.sum(axis=1))[:, None]
    take = lambda x: np.take_along_axis(x, sel, axis=1)  # noqa: E731
    blocks = tasks[sel]
    battery = store.battery[sites, robots]
    critical = battery < critical_energy(store, (sites, robots))
    store.offers[sites, robots, :m] = np.where(slot, blocks, -1)
    store.offer_depot[sites, robots, :m] = np.where(slot, take(depot), -1)
    store.offer_eta[sites, robots, :m] = np.where(slot, take(eta), 0.0)
    store.offer_valid[sites, robots, :m] = slot & (take(need) <= battery[:, None]) & ~critical[:, None]
    dist = np.linalg.norm(store.pos[sites][:, :, None, :] - store.scenario.layout.block_xy[blocks][:, None, :, :], axis=-1)  # (M, n, m)
    own = dist[np.arange(len(robots)), robots]  # (M, m)
    up = ~DOWN[store.status[sites]]
    closer = (dist < own[:, None, :]) & up[:, :, None]
    store.offer_contention[sites, robots, :m] = np.where(slot, closer.sum(axis=1), 0.0)
