"""Static geometry of a site: where blocks, placing poses, depots and chargers are, and paths.

Everything here is fixed for a scenario (it depends on the config and the structure, not on the
episode), so it is computed once and shared by every episode of a :class:`~arl.envs.site.Site`.
Robots drive around the structure's footprint inflated by ``robot.radius + site.clearance`` (the
keep-out box); they place from poses on that box's boundary, spaced so two robots fit side by side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import ConfigError, SiteConfig
from .structure import Structure

_INSET = 1.0  # distance of depots and chargers from the site edge (m)
_CORNER_MARGIN = 0.05  # detour waypoints sit this far outside the keep-out box corners (m)


def perimeter_points(size: float, inset: float, params: np.ndarray) -> np.ndarray:
    """Points on the square of side ``size - 2 inset`` at arc-length fractions ``params`` in [0, 1),
    counter-clockwise from the middle of the bottom edge."""
    half = size / 2 - inset
    side = 2 * half
    s = (np.asarray(params, dtype=float) % 1.0) * 4 * side
    out = np.empty((len(s), 2))
    for i, d in enumerate(s):
        d = (d + half) % (4 * side)  # measured from the bottom-left corner
        edge, t = divmod(d, side)
        corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
        directions = [(1, 0), (0, 1), (-1, 0), (0, -1)]
        cx, cy = corners[int(edge) % 4]
        dx, dy = directions[int(edge) % 4]
        out[i] = (cx + dx * t, cy + dy * t)
    return out


def _segment_hits_box(p: np.ndarray, q: np.ndarray, hx: float, hy: float) -> bool:
    """Whether segment p-q passes through the open box |x| < hx, |y| < hy (Liang-Barsky)."""
    t0, t1 = 0.0, 1.0
    d = q - p
    for pc, dc, h in ((p[0], d[0], hx), (p[1], d[1], hy)):
        for num, den in ((pc + h, -dc), (h - pc, dc)):
            if abs(den) < 1e-12:
                if num <= 0:
                    return False
                continue
            t = num / den
            if den < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 >= t1:
                return False
    return t1 - t0 > 1e-9


def _hits_box(p: np.ndarray, q: np.ndarray, hx: float, hy: float) -> np.ndarray:
    """Vectorized :func:`_segment_hits_box` over broadcast point arrays (..., 2)."""
    p, q = np.broadcast_arrays(p, q)
    d = q - p
    t0 = np.zeros(p.shape[:-1])
    t1 = np.ones(p.shape[:-1])
    ok = np.ones(p.shape[:-1], dtype=bool)
    for axis, h in ((0, hx), (1, hy)):
        pc, dc = p[..., axis], d[..., axis]
        for num, den in ((pc + h, -dc), (h - pc, dc)):
            flat = np.abs(den) < 1e-12
            ok &= ~(flat & (num <= 0))
            t = num / np.where(flat, 1.0, den)
            t0 = np.where(~flat & (den < 0), np.maximum(t0, t), t0)
            t1 = np.where(~flat & (den >= 0), np.minimum(t1, t), t1)
    return ok & (t1 - t0 > 1e-9)


def vector_length(v: np.ndarray) -> np.ndarray:
    """Euclidean length over the last axis, bit for bit as ``np.linalg.norm`` of one vector."""
    return np.sqrt(np.vecdot(v, v))


def _corners(hx: float, hy: float) -> np.ndarray:
    """Detour waypoints just outside the keep-out box's corners, counter-clockwise."""
    cx, cy = hx + _CORNER_MARGIN, hy + _CORNER_MARGIN
    return np.array([(cx, cy), (-cx, cy), (-cx, -cy), (cx, -cy)])


@dataclass
class SiteLayout:
    """Static positions and cost tables of one scenario."""

    block_xy: np.ndarray  # (n_blocks, 2) block centres on the ground plane (m)
    block_height: np.ndarray  # (n_blocks,) height of a block's top above the ground (m)
    keepout: tuple[float, float]  # half extents of the keep-out box around the footprint (m)
    poses: np.ndarray  # (n_poses, 2) placing poses on the keep-out boundary
    pose_reach: np.ndarray  # (n_blocks, n_poses) bool: pose within reach of block
    depots: np.ndarray  # (n_depots, 2)
    chargers: np.ndarray  # (n_chargers, 2)
    depot_pose_dist: np.ndarray  # (n_depots, n_poses) path length depot -> pose (m)
    best_pose: np.ndarray  # (n_depots, n_blocks) best reachable pose for a block from a depot
    carry_dist: np.ndarray  # (n_depots, n_blocks) path length depot -> best pose (m); inf if not stocked
    supply: np.ndarray  # (n_depots, n_blocks) bool: the depot stocks the block
    pose_charger_dist: np.ndarray  # (n_poses,) path length from a pose to its nearest charger (m)

    def path(self, start: np.ndarray, goal: np.ndarray) -> list[np.ndarray]:
        """Shortest waypoint list from ``start`` to ``goal`` around the keep-out box (goal last)."""
        hx, hy = self.keepout
        if abs(start[0]) < hx and abs(start[1]) < hy:  # pushed into the keep-out band: step out first
            out = start.copy()
            axis = 0 if hx - abs(start[0]) < hy - abs(start[1]) else 1
            out[axis] = np.copysign((hx, hy)[axis] + _CORNER_MARGIN, start[axis] if start[axis] != 0 else 1.0)
            return [out, *self.path(out, goal)]
        if not _segment_hits_box(start, goal, hx - 1e-6, hy - 1e-6):
            return [goal]
        nodes = [start, *_corners(hx, hy), goal]
        n = len(nodes)
        best = [math.inf] * n
        prev = [-1] * n
        best[0] = 0.0
        todo = set(range(n))
        while todo:
            u = min(todo, key=lambda i: best[i])
            todo.remove(u)
            if u == n - 1 or best[u] == math.inf:
                break
            for v in todo:
                if _segment_hits_box(nodes[u], nodes[v], hx - 1e-6, hy - 1e-6):
                    continue
                w = best[u] + float(np.linalg.norm(nodes[v] - nodes[u]))
                if w < best[v]:
                    best[v], prev[v] = w, u
        route = []
        node = n - 1
        while node > 0:
            route.append(nodes[node])
            node = prev[node]
        return route[::-1]

    def path_lengths(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """(M, G) lengths of :meth:`path` from each of ``starts`` (M, 2) to each of ``goals`` (G, 2),
        in one vectorized pass: around a convex box a shortest route turns at one corner or at
        two adjacent ones, so the candidates are the straight line and those 12 corner routes."""
        hx, hy = self.keepout
        starts = np.asarray(starts, dtype=float).reshape(-1, 2)
        goals = np.asarray(goals, dtype=float).reshape(-1, 2)
        inside = (np.abs(starts[:, 0]) < hx) & (np.abs(starts[:, 1]) < hy)
        prefix = np.zeros(len(starts))
        if inside.any():  # step out of the keep-out band first, as path() does
            s = starts[inside]
            axis = np.where(hx - np.abs(s[:, 0]) < hy - np.abs(s[:, 1]), 0, 1)
            rows = np.arange(len(s))
            out = s.copy()
            toward = np.where(s[rows, axis] != 0, s[rows, axis], 1.0)
            out[rows, axis] = np.copysign(np.array((hx, hy))[axis] + _CORNER_MARGIN, toward)
            prefix[inside] = vector_length(out - s)
            starts = starts.copy()
            starts[inside] = out
        box = (hx - 1e-6, hy - 1e-6)
        p, q = starts[:, None, :], goals[None, :, :]
        best = np.where(_hits_box(p, q, *box), np.inf, prefix[:, None] + vector_length(q - p))
        corners = _corners(hx, hy)
        to_corner = np.where(_hits_box(p, corners[None], *box), np.inf, prefix[:, None] + vector_length(corners[None] - p))
        from_corner = np.where(_hits_box(corners[None], q.transpose(1, 0, 2), *box), np.inf, vector_length(q.transpose(1, 0, 2) - corners[None]))
        for i in range(4):
            best = np.minimum(best, to_corner[:, i, None] + from_corner[None, :, i])
            for j in ((i + 1) % 4, (i - 1) % 4):
                via = to_corner[:, i, None] + float(vector_length(corners[j] - corners[i]))
                best = np.minimum(best, via + from_corner[None, :, j])
        return best


def _pose_ring(hx: float, hy: float, spacing: float) -> np.ndarray:
    poses = []
    for length, fixed, axis in ((hx, hy, 0), (hx, -hy, 0), (hy, hx, 1), (hy, -hx, 1)):
        n = max(1, int(math.floor(2 * length / spacing)))
        offsets = (np.arange(n) - (n - 1) / 2) * spacing
        for o in offsets:
            poses.append((o, fixed) if axis == 0 else (fixed, o))
    return np.array(poses)


def build_layout(cfg: SiteConfig, structure: Structure) -> SiteLayout:
    """Lay out blocks, placing poses, depots and chargers; precompute carry-path lengths."""
    b = structure.block_size
    nx, ny = structure.footprint
    cells = structure.cells
    block_xy = np.stack([(cells[:, 0] - (nx - 1) / 2) * b, (cells[:, 1] - (ny - 1) / 2) * b], axis=1)
    block_height = (cells[:, 2] + 1) * b
    margin = cfg.robot.radius + cfg.site.clearance
    hx, hy = nx * b / 2 + margin, ny * b / 2 + margin
    if max(hx, hy) + _INSET + 2 * cfg.robot.radius >= cfg.site.size / 2:
        raise ConfigError(
            f"env.site.size: {cfg.site.size} m is too small for structure {structure.name!r} "
            f"(needs more than {2 * (max(hx, hy) + _INSET + 2 * cfg.robot.radius):.1f} m)"
        )
    poses = _pose_ring(hx, hy, spacing=2 * cfg.robot.radius + 0.15)
    dist = np.linalg.norm(block_xy[:, None, :] - poses[None, :, :], axis=-1)
    pose_reach = dist <= cfg.robot.reach
    unreachable = np.flatnonzero(~pose_reach.any(axis=1))
    if unreachable.size:
        worst = float(dist[unreachable].min(axis=1).max())
        raise ConfigError(
            f"env.robot.reach: {cfg.robot.reach} m cannot reach the centre of structure "
            f"{structure.name!r} from outside it (needs >= {worst:.2f} m)"
        )
    n_dep, n_chg = cfg.site.n_depots, cfg.site.n_chargers
    depots = perimeter_points(cfg.site.size, _INSET, np.arange(n_dep) / n_dep)
    n_corner = min(4, n_chg)
    corner_params = 0.125 + 0.25 * np.floor(np.arange(n_corner) * 4 / n_corner)
    extra = n_chg - len(corner_params)
    extra_params = 1 / 16 + np.arange(extra) / max(extra, 1)
    chargers = perimeter_points(cfg.site.size, _INSET, np.concatenate([corner_params, extra_params]))
    layout = SiteLayout(
        block_xy=block_xy,
        block_height=block_height,
        keepout=(hx, hy),
        poses=poses,
        pose_reach=pose_reach,
        depots=depots,
        chargers=chargers,
        depot_pose_dist=np.zeros((n_dep, len(poses))),
        best_pose=np.zeros((n_dep, structure.n_blocks), dtype=np.int64),
        carry_dist=np.zeros((n_dep, structure.n_blocks)),
        pose_charger_dist=np.zeros(len(poses)),
        supply=np.ones((n_dep, structure.n_blocks), dtype=bool),
    )
    layout.depot_pose_dist[:] = layout.path_lengths(depots, poses)
    masked = np.where(pose_reach[None, :, :], layout.depot_pose_dist[:, None, :], np.inf)
    layout.best_pose[:] = masked.argmin(axis=2)
    layout.carry_dist[:] = masked.min(axis=2)
    if cfg.site.depot_supply == "nearest":
        straight = np.linalg.norm(depots[:, None, :] - block_xy[None, :, :], axis=-1)
        stocked = np.lexsort((straight, np.round(layout.carry_dist, 6)), axis=0)[0]
        layout.supply[:] = np.arange(n_dep)[:, None] == stocked[None, :]
        layout.carry_dist[~layout.supply] = np.inf
    layout.pose_charger_dist[:] = layout.path_lengths(poses, chargers).min(axis=1)
    return layout
