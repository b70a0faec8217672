"""Per-robot observations ``[s_local, s_task, s_global]`` and the global ``state``, as numpy.

Sizes depend only on the config (K, neighbour counts, layer bins), never on the number of robots
or blocks, so a policy trained on one scenario runs on another with the same observation config.
Positions are relative to the observing robot and divided by half the site size; times are divided
by ``ETA_SCALE``.
"""

from __future__ import annotations

import numpy as np

from .config import ConfigError
from .site import N_STATUS, Site, Status

ETA_SCALE = 60.0  # seconds that map to 1.0 in time-like features
TASK_SLOT_FEATURES = ("pick_dx", "pick_dy", "place_dx", "place_dy", "eta", "priority", "layer", "contention", "valid")
_OWN = 2 + 2 + 1 + 1 + N_STATUS  # position, velocity, battery, carrying, status one-hot


class ObservationBuilder:
    """Builds observations for one :class:`Site` according to ``cfg.obs``."""

    def __init__(self, site: Site) -> None:
        o = site.cfg.obs
        if not (o.use_local or o.use_task or o.use_global):
            raise ConfigError("env.obs: at least one of use_local, use_task, use_global must be true")
        self.site = site
        self.half = site.cfg.site.size / 2
        self.m_rob, self.m_blk = o.n_near_robots, o.n_near_blocks
        self.local_size = _OWN + 3 * self.m_rob + 4 * self.m_blk + 6 if o.use_local else 0
        self.task_size = len(TASK_SLOT_FEATURES) * site.k + 2 if o.use_task else 0
        self.global_size = site.global_size + 1 if o.use_global else 0
        self.size = self.local_size + self.task_size + self.global_size
        self.state_size = _OWN * site.n + site.global_size

    # ------------------------------------------------------------------ parts
    def _own(self, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        s = self.site
        onehot = np.zeros((s.n, N_STATUS))
        onehot[np.arange(s.n), s.status] = 1.0
        return np.concatenate(
            [
                pos / self.half,
                vel / s.cfg.robot.max_speed,
                (s.battery / s.cfg.robot.battery_capacity)[:, None],
                s.carrying[:, None].astype(float),
                onehot,
            ],
            axis=1,
        )

    def _nearest(self, pos: np.ndarray, points: np.ndarray, m: int, exclude_self: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Relative offsets (n, m, 2), indices (n, m) and present flags (n, m) of the m nearest points."""
        n = pos.shape[0]
        rel = np.zeros((n, m, 2))
        idx = np.zeros((n, m), dtype=np.int64)
        present = np.zeros((n, m))
        if m == 0 or len(points) == 0:
            return rel, idx, present
        diff = points[None, :, :] - pos[:, None, :]
        d2 = (diff**2).sum(-1)
        if exclude_self:
            np.fill_diagonal(d2, np.inf)
        count = min(m, len(points) - int(exclude_self))
        if count <= 0:
            return rel, idx, present
        part = np.argpartition(d2, count - 1, axis=1)[:, :count] if count < d2.shape[1] else np.tile(np.arange(d2.shape[1]), (n, 1))
        order = np.take_along_axis(d2, part, axis=1).argsort(axis=1, kind="stable")
        near = np.take_along_axis(part, order, axis=1)[:, :count]
        rel[:, :count] = np.take_along_axis(diff, near[:, :, None], axis=1)
        idx[:, :count] = near
        present[:, :count] = 1.0
        return rel, idx, present

    def local(self, noise: np.ndarray | None) -> np.ndarray:
        s = self.site
        pos, vel = s.pos, s.vel
        if noise is not None:
            pos = pos + noise[:, :2]
            vel = vel + noise[:, 2:4]
        rob_rel, _, rob_on = self._nearest(pos, s.pos, self.m_rob, exclude_self=True)
        built = np.flatnonzero(s.column_top > 0)
        blk_rel, blk_idx, blk_on = self._nearest(pos, s.column_xy[built], self.m_blk, exclude_self=False)
        height = s.column_top[built][blk_idx] / (s.structure.n_layers * s.structure.block_size) if built.size else np.zeros_like(blk_on)
        lay = s.layout
        dep_rel, dep_idx, _ = self._nearest(pos, lay.depots, 1, exclude_self=False)
        chg_rel, chg_idx, _ = self._nearest(pos, lay.chargers, 1, exclude_self=False)
        parts = [
            self._own(pos, vel),
            (rob_rel / self.half).reshape(s.n, -1),
            rob_on,
            (blk_rel / self.half).reshape(s.n, -1),
            height * blk_on,
            blk_on,
            dep_rel[:, 0] / self.half,
            s.depot_load[dep_idx[:, 0], None] / s.n,
            chg_rel[:, 0] / self.half,
            s.charger_load[chg_idx[:, 0], None] / s.n,
        ]
        return np.concatenate(parts, axis=1)

    def remaining_estimate(self) -> np.ndarray:
        """Estimated seconds until each robot's current task or errand ends (0 when idle)."""
        s = self.site
        cfg = s.cfg
        v = cfg.robot.max_speed
        lay = s.layout
        out = np.zeros(s.n)
        timer = np.where(np.isfinite(s.timer_end), s.timer_end - s.time, 0.0)
        place = cfg.task.place_time + s.block_z[np.maximum(s.task, 0)] * cfg.task.lift_time_per_layer
        for r in range(s.n):
            st = s.status[r]
            if st in (Status.TO_DEPOT, Status.QUEUE_DEPOT, Status.PICKING):
                d, p = s.depot[r], s.pose[r]
                go = np.linalg.norm(lay.depots[d] - s.pos[r]) / v if st == Status.TO_DEPOT else 0.0
                pick = timer[r] if st == Status.PICKING else cfg.task.pick_time
                out[r] = go + pick + lay.depot_pose_dist[d, p] / v + place[r]
            elif st == Status.TO_SITE:
                out[r] = np.linalg.norm(lay.poses[s.pose[r]] - s.pos[r]) / v + place[r]
            elif st in (Status.PLACING, Status.CHARGING, Status.WAITING):
                out[r] = timer[r]
            elif st in (Status.TO_CHARGER, Status.QUEUE_CHARGER):
                out[r] = np.linalg.norm(lay.chargers[s.charger[r]] - s.pos[r]) / v
        return out / ETA_SCALE

    def task(self) -> np.ndarray:
        s = self.site
        lay = s.layout
        offered = s.offers >= 0
        safe = np.where(offered, s.offers, 0)
        depot = np.where(offered, s.offer_depot, 0)
        pick = lay.depots[depot] - s.pos[:, None, :]
        place = lay.block_xy[safe] - s.pos[:, None, :]
        avail = s.available_tasks()
        rank = np.searchsorted(avail, safe) / max(1, len(avail))
        slots = np.stack(
            [
                pick[..., 0] / self.half,
                pick[..., 1] / self.half,
                place[..., 0] / self.half,
                place[..., 1] / self.half,
                s.offer_eta / ETA_SCALE,
                rank,
                s.block_z[safe] / s.cfg.obs.n_layer_bins,
                s.offer_contention / max(1, s.n - 1),
                s.offer_valid.astype(float),
            ],
            axis=-1,
        )
        slots *= offered[..., None]
        return np.concatenate([slots.reshape(s.n, -1), self.remaining_estimate()[:, None], (s.task >= 0)[:, None]], axis=1)

    def global_part(self) -> np.ndarray:
        s = self.site
        age = (s.time - s.snapshot_time) / s.cfg.obs.broadcast_period
        return np.concatenate([s.snapshot, age[:, None]], axis=1)

    # ------------------------------------------------------------------ public
    def observe(self) -> np.ndarray:
        """(n_robots, size) float32 observations of every robot (down robots included)."""
        s = self.site
        o = s.cfg.obs
        parts = []
        if o.use_local:
            sigma = s.cfg.faults.sensor_noise
            noise = s.rng_noise.normal(0.0, sigma, size=(s.n, 4)) if sigma > 0 else None
            parts.append(self.local(noise))
        if o.use_task:
            parts.append(self.task())
        if o.use_global:
            parts.append(self.global_part())
        return np.concatenate(parts, axis=1).astype(np.float32)

    def state(self) -> np.ndarray:
        """(state_size,) float32 global state for centralized critics and mixers (true, not stale)."""
        s = self.site
        return np.concatenate([self._own(s.pos, s.vel).ravel(), s.global_vector()]).astype(np.float32)

