"""Per-robot observations ``[s_local, s_task, s_global, s_class, s_delivery, s_rival, s_backlog]`` and the
global ``state``, as numpy (``s_class``, the robot's class and each offered block's type, only with
``obs.use_classes``; ``s_delivery``, the material deliveries, only with ``obs.use_deliveries``;
``s_rival``, each offered task's foresighted contention, only with ``obs.use_rivals``; ``s_backlog``,
the heavy blocks' backlog against the robots able to lift them, only with ``obs.use_backlog``).

Built for many sites at once: every function reads rows of a :class:`~arl.envs.store.SiteStore`
and returns arrays with a leading site axis, so a batch of B sites costs one vectorized pass.
Sizes depend only on the config (K, neighbour counts, layer bins), never on the number of robots
or blocks, so a policy trained on one scenario runs on another with the same observation config.
Positions are relative to the observing robot and divided by half the site size; times are divided
by ``ETA_SCALE``.
"""

from __future__ import annotations

from typing import Protocol, Sequence

import numpy as np

from .codes import DOWN, N_STATUS, BlockState
from .config import ConfigError
from . import foresight
from .jit import njit
from .store import GLOBAL_HEAD, SiteStore, global_vectors

ETA_SCALE = 60.0  # seconds that map to 1.0 in time-like features
TASK_SLOT_FEATURES = ("pick_dx", "pick_dy", "place_dx", "place_dy", "eta", "priority", "layer", "contention", "valid")
OWN_FEATURES = 2 + 2 + 1 + 1 + N_STATUS  # position, velocity, battery, carrying, status one-hot
_OPEN, _LOCKED = int(BlockState.OPEN), int(BlockState.LOCKED)
BACKLOG_FEATURES = ("heavy_pressure", "heavy_open_per_lifter", "heavy_left")
HEAVY_PRESSURE_CAP = 4.0  # heavy_pressure saturates at this many times a robot's fair share


@njit
def _nearest(px: float, py: float, points: np.ndarray, valid: np.ndarray, skip: int, m: int, idx: np.ndarray,
             d2: np.ndarray) -> int:
    """Indices of the up to ``m`` nearest valid points to (px, py) into ``idx``, nearest first
    (ties by index), leaving out point ``skip``; returns how many were found. ``d2`` is scratch
    space for at least ``len(points)`` squared distances."""
    for i in range(len(points)):
        dx, dy = points[i, 0] - px, points[i, 1] - py
        d2[i] = dx * dx + dy * dy if valid[i] and i != skip else np.inf
    count = 0
    for _ in range(m):
        best = -1
        for i in range(len(points)):
            if d2[i] < np.inf and (best < 0 or d2[i] < d2[best]):
                best = i
        if best < 0:
            break
        idx[count] = best
        d2[best] = np.inf
        count += 1
    return count


@njit
def _local_features(pos, true_pos, vel, battery, carry, status, top, column_xy, depots, chargers, depot_load,
                    charger_load, half, max_speed, capacity, height_scale, m_rob, m_blk, out):
    """s_local of every robot of every site into ``out`` (R, n, local_size): own position,
    velocity, battery, carrying, status one-hot; offsets of the ``m_rob`` nearest robots and the
    ``m_blk`` nearest built columns (with their height), each with a present flag; offset and load
    of the nearest depot and charger. Positions are relative and divided by ``half``."""
    n_sites, n = pos.shape[:2]
    everyone = np.ones(n, dtype=np.bool_)
    every_depot = np.ones(len(depots), dtype=np.bool_)
    every_charger = np.ones(len(chargers), dtype=np.bool_)
    idx = np.empty(max(m_rob, m_blk, 1), dtype=np.int64)
    d2 = np.empty(max(n, len(column_xy), len(depots), len(chargers)))
    out[...] = 0.0
    for b in range(n_sites):
        built = top[b] > 0
        for r in range(n):
            o = out[b, r]
            px, py = pos[b, r, 0], pos[b, r, 1]
            o[0], o[1] = px / half, py / half
            o[2], o[3] = vel[b, r, 0] / max_speed[b, r], vel[b, r, 1] / max_speed[b, r]
            o[4] = battery[b, r] / capacity[b, r]
            o[5] = 1.0 if carry[b, r] else 0.0
            o[6 + status[b, r]] = 1.0
            k = 6 + N_STATUS
            found = _nearest(px, py, true_pos[b], everyone, r, m_rob, idx, d2)
            for j in range(found):
                o[k + 2 * j] = (true_pos[b, idx[j], 0] - px) / half
                o[k + 2 * j + 1] = (true_pos[b, idx[j], 1] - py) / half
                o[k + 2 * m_rob + j] = 1.0
            k += 3 * m_rob
            found = _nearest(px, py, column_xy, built, -1, m_blk, idx, d2)
            for j in range(found):
                o[k + 2 * j] = (column_xy[idx[j], 0] - px) / half
                o[k + 2 * j + 1] = (column_xy[idx[j], 1] - py) / half
                o[k + 2 * m_blk + j] = top[b, idx[j]] / height_scale
                o[k + 3 * m_blk + j] = 1.0
            k += 4 * m_blk
            _nearest(px, py, depots, every_depot, -1, 1, idx, d2)
            o[k], o[k + 1] = (depots[idx[0], 0] - px) / half, (depots[idx[0], 1] - py) / half
            o[k + 2] = depot_load[b, idx[0]] / n
            _nearest(px, py, chargers, every_charger, -1, 1, idx, d2)
            o[k + 3], o[k + 4] = (chargers[idx[0], 0] - px) / half, (chargers[idx[0], 1] - py) / half
            o[k + 5] = charger_load[b, idx[0]] / n


@njit
def _task_features(pos, offers, offer_depot, offer_eta, offer_valid, offer_contention, block_state, task, remaining,
                   depots, block_xy, block_z, half, n_layer_bins, out):
    """s_task of every robot of every site into ``out`` (R, n, 9 K + 2): per candidate slot the
    offsets to its depot and its place, estimated completion time, priority rank among the open
    tasks, layer, contention, valid flag (all zero for an empty slot); then the current task's
    ``remaining`` estimate (R, n) and whether there is one."""
    n_sites, n, k = offers.shape
    n_feat = len(TASK_SLOT_FEATURES)
    before = np.empty(block_state.shape[1], dtype=np.int64)
    for b in range(n_sites):
        n_open = 0
        for t in range(block_state.shape[1]):
            before[t] = n_open
            n_open += block_state[b, t] == _OPEN
        n_open = max(1, n_open)
        for r in range(n):
            o = out[b, r]
            px, py = pos[b, r, 0], pos[b, r, 1]
            for j in range(k):
                offered = offers[b, r, j] >= 0
                t = offers[b, r, j] if offered else 0
                d = offer_depot[b, r, j] if offered else 0
                keep = 1.0 if offered else 0.0
                s = o[j * n_feat : (j + 1) * n_feat]
                s[0] = (depots[d, 0] - px) / half * keep
                s[1] = (depots[d, 1] - py) / half * keep
                s[2] = (block_xy[t, 0] - px) / half * keep
                s[3] = (block_xy[t, 1] - py) / half * keep
                s[4] = offer_eta[b, r, j] / ETA_SCALE * keep
                s[5] = before[t] / n_open * keep
                s[6] = block_z[t] / n_layer_bins * keep
                s[7] = offer_contention[b, r, j] / max(1, n - 1) * keep
                s[8] = (1.0 if offer_valid[b, r, j] else 0.0) * keep
            o[k * n_feat] = remaining[b, r] / ETA_SCALE
            o[k * n_feat + 1] = 1.0 if task[b, r] >= 0 else 0.0


class NoiseSource(Protocol):
    """A site as the observation builder sees it: the source of its sensor noise."""

    rng_noise: np.random.Generator


class ObservationBuilder:
    """Builds the observations of the sites of one store according to ``cfg.obs``; ``sites[b]``
    is the site of store row ``b``."""

    def __init__(self, store: SiteStore, sites: Sequence[NoiseSource]) -> None:
        cfg = store.scenario.cfg
        o = cfg.obs
        if not (o.use_local or o.use_task or o.use_global):
            raise ConfigError("env.obs: at least one of use_local, use_task, use_global must be true")
        self.store = store
        self.sites = sites
        self.cfg = cfg
        self.n = cfg.n_robots
        self.k = cfg.decision.n_candidates
        self.half = cfg.site.size / 2
        self.m_rob, self.m_blk = o.n_near_robots, o.n_near_blocks
        self.local_size = OWN_FEATURES + 3 * self.m_rob + 4 * self.m_blk + 6 if o.use_local else 0
        self.task_size = len(TASK_SLOT_FEATURES) * self.k + 2 if o.use_task else 0
        self.global_size = GLOBAL_HEAD + o.n_layer_bins + 1 if o.use_global else 0
        self.class_size = 2 + 2 * self.k if o.use_classes else 0
        self.delivery_size = 2 + self.k if o.use_deliveries else 0
        self.rival_size = 2 * self.k if o.use_rivals else 0
        self.backlog_size = len(BACKLOG_FEATURES) if o.use_backlog else 0
        # the parts in their order in an observation: observe() splits on it, slot_layout() indexes by it
        part_sizes = (self.local_size, self.task_size, self.global_size, self.class_size, self.delivery_size,
                      self.rival_size, self.backlog_size)
        self.size = sum(part_sizes)
        self.part_ends = np.cumsum(part_sizes)
        self.state_size = OWN_FEATURES * self.n + GLOBAL_HEAD + o.n_layer_bins
        self.column_xy = store.scenario.column_xy
        self.block_z = store.scenario.block_z
        self.height_scale = store.scenario.structure.n_layers * store.scenario.structure.block_size

    # ------------------------------------------------------------------ parts
    def _own(self, rows: np.ndarray, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        st = self.store
        onehot = (st.status[rows][..., None] == np.arange(N_STATUS)).astype(float)
        return np.concatenate(
            [
                pos / self.half,
                vel / st.max_speed[rows][..., None],
                (st.battery[rows] / st.battery_capacity[rows])[..., None],
                st.carry[rows][..., None].astype(float),
                onehot,
            ],
            axis=-1,
        )

    def local(self, rows: np.ndarray, noise: np.ndarray | None, out: np.ndarray) -> None:
        """s_local of every robot of the sites at ``rows`` into ``out`` (R, n, local_size)."""
        st = self.store
        lay = st.scenario.layout
        true_pos = st.pos[rows]
        pos, vel = true_pos, st.vel[rows]
        if noise is not None:
            pos = pos + noise[..., :2]
            vel = vel + noise[..., 2:4]
        _local_features(pos, true_pos, vel, st.battery[rows], st.carry[rows], st.status[rows], st.column_top[rows],
                        self.column_xy, lay.depots, lay.chargers, st.depot_load[rows], st.charger_load[rows], self.half,
                        st.max_speed[rows], st.battery_capacity[rows], self.height_scale, self.m_rob, self.m_blk, out)

    def task(self, rows: np.ndarray, remaining: np.ndarray, out: np.ndarray) -> None:
        """s_task of every robot of the sites at ``rows`` into ``out`` (R, n, task_size): the K
        candidate slots, then the current task's ``remaining`` estimate
        (:func:`~arl.envs.foresight.remaining`) and whether there is one."""
        st = self.store
        lay = st.scenario.layout
        _task_features(
            st.pos[rows], st.offers[rows], st.offer_depot[rows], st.offer_eta[rows], st.offer_valid[rows],
            st.offer_contention[rows], st.block_state[rows], st.task[rows], remaining, lay.depots, lay.block_xy,
            self.block_z, self.half, self.cfg.obs.n_layer_bins, out,
        )

    def global_part(self, rows: np.ndarray, out: np.ndarray) -> None:
        """s_global of every robot of the sites at ``rows`` into ``out`` (R, n, global_size): the
        last broadcast it heard, then its age in broadcast periods."""
        st = self.store
        out[..., :-1] = st.snapshot[rows]
        out[..., -1] = (st.clock[rows][:, None] - st.snapshot_time[rows]) / self.cfg.obs.broadcast_period

    def classes_part(self, rows: np.ndarray, out: np.ndarray) -> None:
        """s_class of every robot of the sites at ``rows`` into ``out`` (R, n, 2 + 2 K): its speed
        limit over the standard robot's, whether it can carry the site's heaviest block; then per
        candidate slot the block's type (over the last type) and its mass (over the heaviest
        block's), zero for an empty slot. Fixed size for any fleet and any number of types."""
        st, cfg = self.store, self.cfg
        k = self.k
        heaviest = st.block_mass[rows].max(axis=1)[:, None]  # (R, 1)
        out[..., 0] = st.max_speed[rows] / cfg.robot.max_speed
        out[..., 1] = st.payload_limit[rows] >= heaviest
        offers = st.offers[rows]
        keep = offers >= 0
        site = np.arange(len(rows))[:, None, None]
        block = np.maximum(offers, 0)
        out[..., 2 : 2 + k] = st.block_type[rows][site, block] / max(1, cfg.blocks.n_types - 1) * keep
        out[..., 2 + k :] = st.block_mass[rows][site, block] / heaviest[:, :, None] * keep

    def deliveries_part(self, rows: np.ndarray, out: np.ndarray) -> None:
        """s_delivery of every robot of the sites at ``rows`` into ``out`` (R, n, 2 + K): the share
        of the structure still to be delivered, the time to the next delivery (1 when none is
        left), then per candidate slot the free stock at its depot in delivery batches (at most 1;
        zero for an empty slot). Without deliveries: 0, 1 and 1 per filled slot."""
        st, sched = self.store, self.store.scenario.deliveries
        clock = st.clock[rows]
        i = np.searchsorted(sched.times, clock + 1e-9, side="right")  # (R,) first delivery still to come
        left = np.append(np.cumsum(sched.counts[::-1])[::-1], 0)[i]
        out[..., 0] = (left / st.scenario.n_blocks)[:, None]
        out[..., 1] = np.minimum((np.append(sched.times, np.inf)[i] - clock) / ETA_SCALE, 1.0)[:, None]
        free = np.minimum((st.depot_stock[rows] - st.depot_load[rows]) / self.cfg.deliveries.batch, 1.0)  # (R, D)
        depot = st.offer_depot[rows]
        out[..., 2:] = np.take_along_axis(free[:, None, :], np.maximum(depot, 0), axis=2) * (depot >= 0)

    def rivals_part(self, rows: np.ndarray, remaining: np.ndarray, out: np.ndarray) -> None:
        """s_rival of every robot of the sites at ``rows`` into ``out`` (R, n, 2 K): per candidate
        slot, how many seconds (over ``ETA_SCALE``, clipped to [-1, 1]) sooner than this robot the
        soonest other robot that is up and can lift the block could reach the slot's depot, from
        when (``remaining``, :func:`~arl.envs.foresight.remaining`) and where its errand ends,
        then the share of the other robots that could be there first (what robots that share
        their plans know; :func:`~arl.envs.foresight.rival_leads`). An empty slot, and a slot no other robot could
        take, read 0 and 0. Unlike the slot's contention it sees that a near robot busy for a
        minute is no rival."""
        lead, first = foresight.rival_leads(self.store, rows, remaining)
        out[..., 0::2] = np.where(np.isfinite(lead), np.clip(lead / ETA_SCALE, -1.0, 1.0), 0.0)
        out[..., 1::2] = first / max(1, self.n - 1)

    def backlog_part(self, rows: np.ndarray, out: np.ndarray) -> None:
        """s_backlog of every robot of the sites at ``rows`` into ``out`` (R, n, 3), the same for
        every robot of a site and read from the live state, like s_task's priority rank (not from
        the stale broadcast of s_global). Heavy blocks are those some robot cannot lift, lifters
        the up robots that can lift the heaviest block (the fleet's two classes: standard robots
        and heavy carriers), and a block is waiting while nobody has claimed it. Then: the waiting
        heavy blocks per lifter over the waiting blocks per up robot (over ``HEAVY_PRESSURE_CAP``,
        at most 1; 1 with heavy blocks waiting and no lifter up), so above 1 / cap the lifters are
        the bottleneck and a light block costs them; the open heavy blocks per lifter, at least
        one (at most 1); the share of the structure that is waiting heavy blocks. All 0 on a site
        whose every robot lifts every block."""
        st = self.store
        mass, payload, state = st.block_mass[rows], st.payload_limit[rows], st.block_state[rows]
        heavy = mass > payload.min(axis=1, keepdims=True)  # (R, B)
        waiting = (state == _LOCKED) | (state == _OPEN)
        up = ~DOWN[st.status[rows]]  # (R, n)
        lifters = (up & (payload >= mass.max(axis=1, keepdims=True))).sum(axis=1)
        heavy_waiting = (heavy & waiting).sum(axis=1)
        share = waiting.sum(axis=1) / np.maximum(1, up.sum(axis=1))  # waiting blocks per up robot
        with np.errstate(divide="ignore", invalid="ignore"):
            pressure = np.where(heavy_waiting > 0, heavy_waiting / lifters / share, 0.0)
        out[..., 0] = np.minimum(pressure / HEAVY_PRESSURE_CAP, 1.0)[:, None]
        out[..., 1] = np.minimum((heavy & (state == _OPEN)).sum(axis=1) / np.maximum(1, lifters), 1.0)[:, None]
        out[..., 2] = (heavy_waiting / mass.shape[1])[:, None]

    # ------------------------------------------------------------------ public
    def slot_layout(self) -> tuple[np.ndarray, np.ndarray]:
        """Where each candidate slot's features lie in an observation, for encoders that treat the
        K slots alike: ``slots`` (K, F) indices (its s_task features, then with ``use_classes`` its
        block type and mass, with ``use_deliveries`` its depot's free stock, with ``use_rivals`` its
        rival lead and share) and ``context`` (C,) the indices of every other feature; without
        ``use_task`` no slots (``(0, 0)``)."""
        o, k = self.cfg.obs, self.k
        if not o.use_task:
            return np.zeros((0, 0), dtype=np.int64), np.arange(self.size)
        n_feat = len(TASK_SLOT_FEATURES)
        task0, _, class0, delivery0, rival0, _ = self.part_ends[:-1]
        columns = [task0 + np.arange(k)[:, None] * n_feat + np.arange(n_feat)]
        if o.use_classes:
            columns += [class0 + 2 + np.arange(k)[:, None], class0 + 2 + k + np.arange(k)[:, None]]
        if o.use_deliveries:
            columns.append(delivery0 + 2 + np.arange(k)[:, None])
        if o.use_rivals:
            columns.append(rival0 + 2 * np.arange(k)[:, None] + np.arange(2))
        slots = np.concatenate(columns, axis=1)
        context = np.setdiff1d(np.arange(self.size), slots.ravel())
        return slots, context

    def speed_column(self) -> int | None:
        """The observation index of the robot's speed limit over the standard robot's (s_class's
        first feature): 1 for a standard robot, below 1 for a heavy carrier; None without
        ``use_classes``. Whether it tells the classes apart depends on the fleets
        (:func:`~arl.envs.config.slow_heavy_carriers`), which the cores check."""
        return int(self.part_ends[2]) if self.cfg.obs.use_classes else None

    def observe(self, rows: Sequence[int] | np.ndarray) -> np.ndarray:
        """(len(rows), n_robots, size) float32 observations of every robot (down robots included)
        of the sites at ``rows``."""
        rows = np.asarray(rows, dtype=np.int64)
        o = self.cfg.obs
        out = np.empty((len(rows), self.n, self.size), dtype=np.float32)  # the parts write their float64 values into it
        local, task, glob, classes, deliveries, rivals, backlog = np.split(out, self.part_ends[:-1], axis=-1)
        if o.use_local:
            sigma = self.cfg.faults.sensor_noise
            noise = None
            if sigma > 0:
                noise = np.stack([self.sites[b].rng_noise.normal(0.0, sigma, size=(self.n, 4)) for b in rows])
            self.local(rows, noise, local)
        remaining = foresight.remaining(self.store, rows) if o.use_task or o.use_rivals else None
        if o.use_task:
            self.task(rows, remaining, task)
        if o.use_global:
            self.global_part(rows, glob)
        if o.use_classes:
            self.classes_part(rows, classes)
        if o.use_deliveries:
            self.deliveries_part(rows, deliveries)
        if o.use_rivals:
            self.rivals_part(rows, remaining, rivals)
        if o.use_backlog:
            self.backlog_part(rows, backlog)
        return out

    def state(self, rows: Sequence[int] | np.ndarray) -> np.ndarray:
        """(len(rows), state_size) float32 global state for centralized critics and mixers (true,
        not stale)."""
        rows = np.asarray(rows, dtype=np.int64)
        st = self.store
        own = self._own(rows, st.pos[rows], st.vel[rows]).reshape(len(rows), -1)
        glob = global_vectors(st, rows)
        return np.concatenate([own, glob], axis=-1).astype(np.float32)
