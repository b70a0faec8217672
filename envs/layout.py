"""Static geometry of a site: where blocks, placing poses, depots and chargers are, and paths.

Everything here is fixed for a scenario (it depends on the config and the structure, not on the
episode), so it is computed once and shared by every episode of a :class:`~arl.envs.site.Site`;
:meth:`SiteLayout.errand_ends` looks up in these tables where a robot's errand ends, given the
episode's status and pose or charger indices.
Robots drive around the structure's footprint inflated by ``robot.radius + site.clearance`` (the
keep-out box); they place from poses on that box's boundary, spaced so two robots fit side by side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .codes import CHARGE_ERRAND, WORKING
from .config import ConfigError, SiteConfig
from .jit import length, njit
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


@njit
def _segment_hits_box(px: float, py: float, qx: float, qy: float, hx: float, hy: float) -> bool:
    """Whether segment p-q passes through the open box |x| < hx, |y| < hy (Liang-Barsky)."""
    t0, t1 = 0.0, 1.0
    for axis in range(2):
        pc, dc, h = (px, qx - px, hx) if axis == 0 else (py, qy - py, hy)
        for side in range(2):
            num, den = (pc + h, -dc) if side == 0 else (h - pc, dc)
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


@njit
def _step_out(sx: float, sy: float, hx: float, hy: float) -> tuple[float, float]:
    """Where a start pushed into the keep-out band leaves it: straight out through the nearer side."""
    if hx - abs(sx) < hy - abs(sy):
        return math.copysign(hx + _CORNER_MARGIN, sx if sx != 0 else 1.0), sy
    return sx, math.copysign(hy + _CORNER_MARGIN, sy if sy != 0 else 1.0)


@njit
def _corners(hx: float, hy: float) -> np.ndarray:
    """Detour waypoints just outside the keep-out box's corners, counter-clockwise."""
    cx, cy = hx + _CORNER_MARGIN, hy + _CORNER_MARGIN
    return np.array([(cx, cy), (-cx, cy), (-cx, -cy), (cx, -cy)])


@njit
def _route(sx: float, sy: float, gx: float, gy: float, hx: float, hy: float) -> np.ndarray:
    """(k, 2) waypoints of the shortest route around the keep-out box, goal last: Dijkstra over the
    start, the four corner waypoints and the goal."""
    out = np.empty((6, 2))
    k = 0
    if abs(sx) < hx and abs(sy) < hy:
        sx, sy = _step_out(sx, sy, hx, hy)
        out[0, 0], out[0, 1] = sx, sy
        k = 1
    bx, by = hx - 1e-6, hy - 1e-6
    if not _segment_hits_box(sx, sy, gx, gy, bx, by):
        out[k, 0], out[k, 1] = gx, gy
        return out[: k + 1]
    nodes = np.empty((6, 2))
    nodes[0, 0], nodes[0, 1] = sx, sy
    nodes[1:5] = _corners(hx, hy)
    nodes[5, 0], nodes[5, 1] = gx, gy
    best = np.full(6, np.inf)
    prev = np.full(6, -1)
    done = np.zeros(6, dtype=np.bool_)
    best[0] = 0.0
    for _ in range(6):
        u = -1
        for i in range(6):
            if not done[i] and (u < 0 or best[i] < best[u]):
                u = i
        done[u] = True
        if u == 5 or best[u] == np.inf:
            break
        for v in range(6):
            if done[v] or _segment_hits_box(nodes[u, 0], nodes[u, 1], nodes[v, 0], nodes[v, 1], bx, by):
                continue
            w = best[u] + length(nodes[v, 0] - nodes[u, 0], nodes[v, 1] - nodes[u, 1])
            if w < best[v]:
                best[v], prev[v] = w, u
    hops = 0
    node = 5
    while node > 0:
        hops += 1
        node = prev[node]
    node = 5
    for i in range(hops):
        out[k + hops - 1 - i] = nodes[node]
        node = prev[node]
    return out[: k + hops]


@njit
def _path_lengths(starts: np.ndarray, goals: np.ndarray, hx: float, hy: float) -> np.ndarray:
    """(M, G) lengths of :func:`_route` from each start to each goal without building the routes:
    around a convex box a shortest route is straight or turns at one corner or at two adjacent
    ones, so it is the shortest of the straight line and those 12 corner routes."""
    bx, by = hx - 1e-6, hy - 1e-6
    corners = _corners(hx, hy)
    from_corner = np.empty((len(goals), 4))
    for g in range(len(goals)):
        for i in range(4):
            cx, cy = corners[i]
            hit = _segment_hits_box(cx, cy, goals[g, 0], goals[g, 1], bx, by)
            from_corner[g, i] = np.inf if hit else length(goals[g, 0] - cx, goals[g, 1] - cy)
    between = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            between[i, j] = length(corners[j, 0] - corners[i, 0], corners[j, 1] - corners[i, 1])
    out = np.empty((len(starts), len(goals)))
    to_corner = np.empty(4)
    for m in range(len(starts)):
        sx, sy = starts[m]
        prefix = 0.0
        if abs(sx) < hx and abs(sy) < hy:
            ox, oy = _step_out(sx, sy, hx, hy)
            prefix = length(ox - sx, oy - sy)
            sx, sy = ox, oy
        for i in range(4):
            cx, cy = corners[i]
            hit = _segment_hits_box(sx, sy, cx, cy, bx, by)
            to_corner[i] = np.inf if hit else prefix + length(cx - sx, cy - sy)
        for g in range(len(goals)):
            gx, gy = goals[g]
            best = np.inf if _segment_hits_box(sx, sy, gx, gy, bx, by) else prefix + length(gx - sx, gy - sy)
            for i in range(4):
                best = min(best, to_corner[i] + from_corner[g, i])
                for j in ((i + 1) % 4, (i + 3) % 4):
                    best = min(best, to_corner[i] + between[i, j] + from_corner[g, j])
            out[m, g] = best
    return out


@dataclass
class SiteLayout:
    """Static positions and cost tables of one scenario."""

    block_xy: np.ndarray  # (n_blocks, 2) block centres on the ground plane (m)
    block_height: np.ndarray  # (n_blocks,) height of a block's top above the ground (m)
    fence: tuple[float, float]  # half extents of the structure's footprint, fenced off for the robots (m)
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
        return list(_route(float(start[0]), float(start[1]), float(goal[0]), float(goal[1]), *self.keepout))

    def blocked(self, start: np.ndarray, end: np.ndarray, radius: float) -> bool:
        """Whether a robot of ``radius`` driving straight from ``start`` to ``end`` runs into the
        fenced footprint (or starts pressed against it)."""
        fx, fy = self.fence
        return bool(_segment_hits_box(float(start[0]), float(start[1]), float(end[0]), float(end[1]), fx + radius, fy + radius))

    def errand_ends(self, status: np.ndarray, pose: np.ndarray, charger: np.ndarray, pos: np.ndarray) -> np.ndarray:
        """(..., 2) where each robot's current errand ends, for robots of ``status``, ``pose``,
        ``charger`` (...) at ``pos`` (..., 2): the placing pose of the block it fetches, carries or
        places, its charger on a charging errand, else where it is. The one rule that the planners'
        errand estimates (``algos.errands``) and the rival observation share."""
        on_task = (WORKING[status] & (pose >= 0))[..., None]
        on_charge = (CHARGE_ERRAND[status] & (charger >= 0))[..., None]
        ends = np.where(on_task, self.poses[np.maximum(pose, 0)], pos)
        return np.where(on_charge, self.chargers[np.maximum(charger, 0)], ends)

    def path_lengths(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """(M, G) lengths of :meth:`path` from each of ``starts`` (M, 2) to each of ``goals`` (G, 2)."""
        starts = np.asarray(starts, dtype=float).reshape(-1, 2)
        goals = np.asarray(goals, dtype=float).reshape(-1, 2)
        return _path_lengths(starts, goals, *self.keepout)


def _pose_ring(hx: float, hy: float, spacing: float) -> np.ndarray:
    poses = []
    for length, fixed, axis in ((hx, hy, 0), (hx, -hy, 0), (hy, hx, 1), (hy, -hx, 1)):
        n = max(1, int(math.floor(2 * length / spacing)))
        offsets = (np.arange(n) - (n - 1) / 2) * spacing
        for o in offsets:
            poses.append((o, fixed) if axis == 0 else (fixed, o))
    return np.array(poses)


def block_types(cfg: SiteConfig, structure: Structure) -> np.ndarray:
    """(n_blocks,) type of every block (``env.blocks``): by layer, by diagonal stripes of
    columns, or drawn with the assignment's own seed."""
    n, cells = cfg.blocks.n_types, structure.cells
    if cfg.blocks.assignment == "layer":
        return cells[:, 2] % n
    if cfg.blocks.assignment == "stripes":
        return (cells[:, 0] + cells[:, 1]) % n
    return np.random.default_rng(cfg.blocks.seed).integers(n, size=structure.n_blocks)


def _stock(cfg: SiteConfig, structure: Structure, depots: np.ndarray, block_xy: np.ndarray,
           carry_dist: np.ndarray) -> np.ndarray:
    """(n_depots, n_blocks) which depot stocks which block under ``site.depot_supply`` ``nearest``
    (only the depot with the shortest carry, ties by straight distance) or ``typed`` (the depots
    of the block's type: depot d stocks type d mod ``blocks.n_types``)."""
    n_dep = len(depots)
    if cfg.site.depot_supply == "nearest":
        straight = np.linalg.norm(depots[:, None, :] - block_xy[None, :, :], axis=-1)
        stocked = np.lexsort((straight, np.round(carry_dist, 6)), axis=0)[0]
        return np.arange(n_dep)[:, None] == stocked[None, :]
    if n_dep < cfg.blocks.n_types:
        raise ConfigError(f"env.site.n_depots: must be >= env.blocks.n_types ({cfg.blocks.n_types}) with "
                          f"depot_supply typed (each type needs a depot), got {n_dep}")
    return (np.arange(n_dep)[:, None] % cfg.blocks.n_types) == block_types(cfg, structure)[None, :]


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
        fence=(nx * b / 2, ny * b / 2),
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
    if cfg.site.depot_supply != "all":
        layout.supply[:] = _stock(cfg, structure, depots, block_xy, layout.carry_dist)
        layout.carry_dist[~layout.supply] = np.inf
    layout.pose_charger_dist[:] = layout.path_lengths(poses, chargers).min(axis=1)
    return layout
