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
from .config import SiteConfig
from .store import SiteStore


def charger_energy(cfg: SiteConfig, dist: np.ndarray | float) -> np.ndarray:
    """Energy (J) to drive ``dist`` metres unloaded at full speed, idle power included."""
    e = cfg.energy
    rolling = e.rolling_coeff * cfg.robot.mass * e.gravity * np.asarray(dist) / e.drive_efficiency
    return rolling + e.idle_power * np.asarray(dist) / cfg.robot.max_speed


def critical_energy(store: SiteStore, pos: np.ndarray) -> np.ndarray:
    """Battery level (J) below which a robot at ``pos`` (..., 2) must head for a charger: twice
    the reserve plus 1.5 times the energy to reach the nearest one."""
    cfg = store.cfg
    d = np.linalg.norm(pos[..., None, :] - store.layout.chargers, axis=-1).min(axis=-1)
    return 2 * cfg.robot.battery_reserve * cfg.robot.battery_capacity + 1.5 * charger_energy(cfg, d)


def task_estimates(store: SiteStore, sites: np.ndarray, robots: np.ndarray, tasks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, T) estimated completion time (s), best depot, and energy needed (J, incl. the way to a
    charger and the reserve) for robot ``robots[i]`` of site ``sites[i]`` doing each of ``tasks``."""
    cfg = store.cfg
    lay = store.layout
    v, a = cfg.robot.max_speed, cfg.robot.max_accel
    dist = lay.path_lengths(store.pos[sites, robots], lay.depots)  # (M, D)
    wait = store.depot_load[sites] * cfg.task.pick_time / cfg.site.depot_capacity  # (M, D)
    carry = lay.carry_dist[:, tasks]  # (D, T)
    accel_penalty = v / a  # two legs, each loses v/(2a) accelerating and v/(2a) braking
    total = (dist[:, :, None] + carry[None]) / v + wait[:, :, None]
    depot = total.argmin(axis=1)  # (M, T)
    pick = lambda x: np.take_along_axis(x, depot[:, None, :], axis=1)[:, 0]  # noqa: E731
    z = store.block_z[tasks]
    handling = cfg.task.pick_time + cfg.task.place_time + z * cfg.task.lift_time_per_layer
    eta = pick(total) + handling + 2 * accel_penalty
    e = cfg.energy
    g, m, mb = e.gravity, cfg.robot.mass, store.structure.block_mass
    to_depot = np.take_along_axis(dist, depot, axis=1)
    roll = e.rolling_coeff * g * (m * to_depot + (m + mb) * pick(np.broadcast_to(carry, total.shape))) / e.drive_efficiency
    kinetic = (m + (m + mb)) * v * v / 2 / e.drive_efficiency
    lift = store.lift_energy[tasks]
    pose = lay.best_pose[depot, tasks]
    home = charger_energy(cfg, lay.pose_charger_dist[pose])
    need = roll + kinetic + lift + e.idle_power * eta + home + cfg.robot.battery_reserve * cfg.robot.battery_capacity
    return eta, depot, need


def compute_offers(store: SiteStore, rows: Sequence[int] | np.ndarray) -> None:
    """Fill the K candidate slots of every deciding robot of the sites at ``rows`` (all other
    robots get empty slots)."""
    rows = np.asarray(rows, dtype=np.int64)
    k = store.cfg.decision.n_candidates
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
    is_open = open_[which][:, tasks]  # (M, T)
    n_prio = {"priority": k, "eta": 0, "mixed": (k + 1) // 2}[store.cfg.decision.offer]
    eta, depot, need = task_estimates(store, sites, robots, tasks)
    rank = np.cumsum(is_open, axis=1) - is_open
    key = np.where(is_open, np.where(rank < n_prio, -np.inf, eta), np.inf)
    sel = np.argsort(key, axis=1, kind="stable")[:, :k]  # (M, m)
    m = sel.shape[1]
    slot = np.arange(m) < np.minimum(k, is_open.sum(axis=1))[:, None]
    take = lambda x: np.take_along_axis(x, sel, axis=1)  # noqa: E731
    blocks = tasks[sel]
    battery = store.battery[sites, robots]
    critical = battery < critical_energy(store, store.pos[sites, robots])
    store.offers[sites, robots, :m] = np.where(slot, blocks, -1)
    store.offer_depot[sites, robots, :m] = np.where(slot, take(depot), -1)
    store.offer_eta[sites, robots, :m] = np.where(slot, take(eta), 0.0)
    store.offer_valid[sites, robots, :m] = slot & (take(need) <= battery[:, None]) & ~critical[:, None]
    dist = np.linalg.norm(store.pos[sites][:, :, None, :] - store.layout.block_xy[blocks][:, None, :, :], axis=-1)  # (M, n, m)
    own = dist[np.arange(len(robots)), robots]  # (M, m)
    up = ~DOWN[store.status[sites]]
    closer = (dist < own[:, None, :]) & up[:, :, None]
    store.offer_contention[sites, robots, :m] = np.where(slot, closer.sum(axis=1), 0.0)
