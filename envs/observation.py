"""Per-robot observations ``[s_local, s_task, s_global]`` and the global ``state``, as numpy.

Built for many sites at once: every function reads rows of a :class:`~arl.envs.store.SiteStore`
and returns arrays with a leading site axis, so a batch of B sites costs one vectorized pass.
Sizes depend only on the config (K, neighbour counts, layer bins), never on the number of robots
or blocks, so a policy trained on one scenario runs on another with the same observation config.
Positions are relative to the observing robot and divided by half the site size; times are divided
by ``ETA_SCALE``.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .codes import N_STATUS, BlockState, Status
from .config import ConfigError
from .layout import vector_length
from .store import GLOBAL_HEAD, SiteStore

ETA_SCALE = 60.0  # seconds that map to 1.0 in time-like features
TASK_SLOT_FEATURES = ("pick_dx", "pick_dy", "place_dx", "place_dy", "eta", "priority", "layer", "contention", "valid")
_OWN = 2 + 2 + 1 + 1 + N_STATUS  # position, velocity, battery, carrying, status one-hot
_FETCHING = (Status.TO_DEPOT, Status.QUEUE_DEPOT, Status.PICKING)
_TIMED = (Status.PLACING, Status.CHARGING, Status.WAITING)
_TO_CHARGER = (Status.TO_CHARGER, Status.QUEUE_CHARGER)


def _nearest(pos: np.ndarray, points: np.ndarray, m: int, valid: np.ndarray | None, exclude_self: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Offsets (R, n, m, 2), indices (R, n, m) and present flags (R, n, m) of the m nearest of
    ``points`` (R, P, 2) to each of ``pos`` (R, n, 2); ``valid`` (R, P) masks points out."""
    r, n = pos.shape[:2]
    count = min(m, points.shape[1])
    if count == 0:
        return np.zeros((r, n, m, 2)), np.zeros((r, n, m), dtype=np.int64), np.zeros((r, n, m))
    diff = points[:, None, :, :] - pos[:, :, None, :]
    d2 = (diff**2).sum(-1)
    if valid is not None:
        d2 = np.where(valid[:, None, :], d2, np.inf)
    if exclude_self:
        d2[:, np.arange(n), np.arange(n)] = np.inf
    if count < d2.shape[-1]:
        part = np.argpartition(d2, count - 1, axis=-1)[..., :count]
    else:
        part = np.broadcast_to(np.arange(count), d2.shape)
    order = np.take_along_axis(d2, part, axis=-1).argsort(axis=-1, kind="stable")
    near = np.take_along_axis(part, order, axis=-1)
    present = np.isfinite(np.take_along_axis(d2, near, axis=-1))
    rel = np.where(present[..., None], np.take_along_axis(diff, near[..., None], axis=2), 0.0)
    pad = m - count
    if pad:
        rel = np.concatenate([rel, np.zeros((r, n, pad, 2))], axis=2)
        near = np.concatenate([near, np.zeros((r, n, pad), dtype=np.int64)], axis=2)
        present = np.concatenate([present, np.zeros((r, n, pad), dtype=bool)], axis=2)
    return rel, near, present.astype(float)


class ObservationBuilder:
    """Builds the observations of the sites of one store according to ``cfg.obs``."""

    def __init__(self, store: SiteStore) -> None:
        cfg = store.cfg
        o = cfg.obs
        if not (o.use_local or o.use_task or o.use_global):
            raise ConfigError("env.obs: at least one of use_local, use_task, use_global must be true")
        self.store = store
        self.cfg = cfg
        self.n = cfg.n_robots
        self.k = cfg.decision.n_candidates
        self.half = cfg.site.size / 2
        self.m_rob, self.m_blk = o.n_near_robots, o.n_near_blocks
        self.local_size = _OWN + 3 * self.m_rob + 4 * self.m_blk + 6 if o.use_local else 0
        self.task_size = len(TASK_SLOT_FEATURES) * self.k + 2 if o.use_task else 0
        self.global_size = GLOBAL_HEAD + o.n_layer_bins + 1 if o.use_global else 0
        self.size = self.local_size + self.task_size + self.global_size
        self.state_size = _OWN * self.n + GLOBAL_HEAD + o.n_layer_bins
        self.column_xy = store.column_xy
        self.block_z = store.block_z
        self.height_scale = store.structure.n_layers * store.structure.block_size

    # ------------------------------------------------------------------ parts
    def _own(self, rows: np.ndarray, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        st = self.store
        robot = self.cfg.robot
        onehot = (st.status[rows][..., None] == np.arange(N_STATUS)).astype(float)
        return np.concatenate(
            [
                pos / self.half,
                vel / robot.max_speed,
                (st.battery[rows] / robot.battery_capacity)[..., None],
                st.carry[rows][..., None].astype(float),
                onehot,
            ],
            axis=-1,
        )

    def local(self, rows: np.ndarray, noise: np.ndarray | None) -> np.ndarray:
        st = self.store
        lay = st.layout
        true_pos = st.pos[rows]
        pos, vel = true_pos, st.vel[rows]
        if noise is not None:
            pos = pos + noise[..., :2]
            vel = vel + noise[..., 2:4]
        r, n = len(rows), self.n
        rob_rel, _, rob_on = _nearest(pos, true_pos, self.m_rob, None, exclude_self=True)
        top = st.column_top[rows]
        columns = np.broadcast_to(self.column_xy, (r, *self.column_xy.shape))
        blk_rel, blk_idx, blk_on = _nearest(pos, columns, self.m_blk, top > 0, exclude_self=False)
        height = np.take_along_axis(top[:, None, :], blk_idx, axis=-1) / self.height_scale
        fixed = lambda points: np.broadcast_to(points, (r, *points.shape))  # noqa: E731
        dep_rel, dep_idx, _ = _nearest(pos, fixed(lay.depots), 1, None, exclude_self=False)
        chg_rel, chg_idx, _ = _nearest(pos, fixed(lay.chargers), 1, None, exclude_self=False)
        parts = [
            self._own(rows, pos, vel),
            (rob_rel / self.half).reshape(r, n, -1),
            rob_on,
            (blk_rel / self.half).reshape(r, n, -1),
            height * blk_on,
            blk_on,
            dep_rel[:, :, 0] / self.half,
            np.take_along_axis(st.depot_load[rows], dep_idx[:, :, 0], axis=1)[..., None] / n,
            chg_rel[:, :, 0] / self.half,
            np.take_along_axis(st.charger_load[rows], chg_idx[:, :, 0], axis=1)[..., None] / n,
        ]
        return np.concatenate(parts, axis=-1)

    def remaining_estimate(self, rows: np.ndarray) -> np.ndarray:
        """(R, n) estimated seconds until each robot's current task or errand ends (0 when idle),
        divided by ``ETA_SCALE``."""
        st, cfg = self.store, self.cfg
        lay = st.layout
        v = cfg.robot.max_speed
        status, pos = st.status[rows], st.pos[rows]
        timer_end = st.timer_end[rows]
        timer = np.where(np.isfinite(timer_end), timer_end - st.clock[rows][:, None], 0.0)
        place = cfg.task.place_time + self.block_z[np.maximum(st.task[rows], 0)] * cfg.task.lift_time_per_layer
        d, p, c = (np.maximum(getattr(st, name)[rows], 0) for name in ("depot", "pose", "charger"))
        go = np.where(status == Status.TO_DEPOT, vector_length(lay.depots[d] - pos) / v, 0.0)
        pick = np.where(status == Status.PICKING, timer, cfg.task.pick_time)
        fetch = go + pick + lay.depot_pose_dist[d, p] / v + place
        carry = vector_length(lay.poses[p] - pos) / v + place
        charge = vector_length(lay.chargers[c] - pos) / v
        out = np.select(
            [np.isin(status, _FETCHING), status == Status.TO_SITE, np.isin(status, _TIMED), np.isin(status, _TO_CHARGER)],
            [fetch, carry, timer, charge],
            0.0,
        )
        return out / ETA_SCALE

    def task(self, rows: np.ndarray) -> np.ndarray:
        st = self.store
        lay = st.layout
        r, n = len(rows), self.n
        offers = st.offers[rows]
        pos = st.pos[rows][:, :, None, :]
        offered = offers >= 0
        safe = np.where(offered, offers, 0)
        depot = np.where(offered, st.offer_depot[rows], 0)
        pick = lay.depots[depot] - pos
        place = lay.block_xy[safe] - pos
        open_ = st.block_state[rows] == BlockState.OPEN
        before = np.cumsum(open_, axis=1) - open_
        n_open = np.maximum(1, open_.sum(axis=1))
        rank = np.take_along_axis(before, safe.reshape(r, -1), axis=1).reshape(safe.shape) / n_open[:, None, None]
        slots = np.stack(
            [
                pick[..., 0] / self.half,
                pick[..., 1] / self.half,
                place[..., 0] / self.half,
                place[..., 1] / self.half,
                st.offer_eta[rows] / ETA_SCALE,
                rank,
                self.block_z[safe] / self.cfg.obs.n_layer_bins,
                st.offer_contention[rows] / max(1, n - 1),
                st.offer_valid[rows].astype(float),
            ],
            axis=-1,
        )
        slots *= offered[..., None]
        task = st.task[rows]
        return np.concatenate([slots.reshape(r, n, -1), self.remaining_estimate(rows)[..., None], (task >= 0)[..., None]], axis=-1)

    def global_part(self, rows: np.ndarray) -> np.ndarray:
        st = self.store
        age = (st.clock[rows][:, None] - st.snapshot_time[rows]) / self.cfg.obs.broadcast_period
        return np.concatenate([st.snapshot[rows], age[..., None]], axis=-1)

    # ------------------------------------------------------------------ public
    def observe(self, rows: Sequence[int] | np.ndarray) -> np.ndarray:
        """(len(rows), n_robots, size) float32 observations of every robot (down robots included)
        of the sites at ``rows``."""
        rows = np.asarray(rows, dtype=np.int64)
        o = self.cfg.obs
        parts = []
        if o.use_local:
            sigma = self.cfg.faults.sensor_noise
            noise = None
            if sigma > 0:
                noise = np.stack([self.store.sites[b].rng_noise.normal(0.0, sigma, size=(self.n, 4)) for b in rows])
            parts.append(self.local(rows, noise))
        if o.use_task:
            parts.append(self.task(rows))
        if o.use_global:
            parts.append(self.global_part(rows))
        return np.concatenate(parts, axis=-1).astype(np.float32)

    def state(self, rows: Sequence[int] | np.ndarray) -> np.ndarray:
        """(len(rows), state_size) float32 global state for centralized critics and mixers (true,
        not stale)."""
        rows = np.asarray(rows, dtype=np.int64)
        st = self.store
        own = self._own(rows, st.pos[rows], st.vel[rows]).reshape(len(rows), -1)
        glob = np.stack([st.sites[b].global_vector() for b in rows])
        return np.concatenate([own, glob], axis=-1).astype(np.float32)
