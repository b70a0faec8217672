"""What robots that share their plans know of each other: when each robot's current errand ends
(:func:`remaining`) and, per offered task, how much sooner than a robot the soonest other robot
able to lift the block could reach the task's depot (:func:`rival_leads`).

s_task and s_rival show these (:mod:`arl.envs.observation`), and the simulator records the lead a
robot held when it claimed a task, for the marginal-completion event (:mod:`arl.envs.site`), so
both read one rule. Estimates only: no queues at depots or chargers, and for a robot on its way to
a charger not the charge itself.
"""

from __future__ import annotations

import numpy as np

from .codes import DOWN, Status
from .jit import length, njit
from .layout import _path_lengths
from .store import SiteStore

# a claim's lead of this many seconds (about a pick, a place and a short drive) or more earns the
# full marginal-completion event
LEAD_HORIZON = 10.0
_TO_DEPOT, _QUEUE_DEPOT, _PICKING = int(Status.TO_DEPOT), int(Status.QUEUE_DEPOT), int(Status.PICKING)
_TO_SITE, _PLACING, _CHARGING, _WAITING = int(Status.TO_SITE), int(Status.PLACING), int(Status.CHARGING), int(Status.WAITING)
_TO_CHARGER, _QUEUE_CHARGER = int(Status.TO_CHARGER), int(Status.QUEUE_CHARGER)


@njit
def _timer(timer_end: float, now: float) -> float:
    """Seconds left on a robot's timer (0 when it has none)."""
    return timer_end - now if np.isfinite(timer_end) else 0.0


@njit
def _remaining(status, timer, pos, task, depot, pose, charger, depots, poses, chargers, depot_pose_dist, block_z, v,
               pick_time, place_time, lift_time) -> float:
    """Estimated seconds until a robot's current task or errand ends (0 when it has none)."""
    place = place_time + block_z[max(task, 0)] * lift_time
    d, p, c = max(depot, 0), max(pose, 0), max(charger, 0)
    if status == _TO_DEPOT or status == _QUEUE_DEPOT or status == _PICKING:
        go = length(depots[d, 0] - pos[0], depots[d, 1] - pos[1]) / v if status == _TO_DEPOT else 0.0
        pick = timer if status == _PICKING else pick_time
        return go + pick + depot_pose_dist[d, p] / v + place
    if status == _TO_SITE:
        return length(poses[p, 0] - pos[0], poses[p, 1] - pos[1]) / v + place
    if status == _PLACING or status == _CHARGING or status == _WAITING:
        return timer
    if status == _TO_CHARGER or status == _QUEUE_CHARGER:
        return length(chargers[c, 0] - pos[0], chargers[c, 1] - pos[1]) / v
    return 0.0


@njit
def _remaining_all(status, timer_end, clock, pos, task, depot, pose, charger, depots, poses, chargers, depot_pose_dist,
                   block_z, v, pick_time, place_time, lift_time, out):
    """:func:`_remaining` of every robot of every site into ``out`` (R, n)."""
    for b in range(status.shape[0]):
        for r in range(status.shape[1]):
            out[b, r] = _remaining(status[b, r], _timer(timer_end[b, r], clock[b]), pos[b, r], task[b, r], depot[b, r],
                                   pose[b, r], charger[b, r], depots, poses, chargers, depot_pose_dist, block_z, v[b, r],
                                   pick_time, place_time, lift_time)


@njit
def _rival_leads(pos, offers, offer_depot, status, ready, ends, depots, block_mass, payload_limit, v, hx, hy, wanted,
                 lead, first):
    """Per robot and candidate slot of every site, into ``lead`` and ``first`` (R, n, K): how many
    seconds sooner than this robot the soonest other robot that is up and can lift the block could
    reach the slot's depot, counting the rest of its errand (``ready`` (R, n)) and setting out from
    where the errand ends (``ends`` (R, n, 2)), and how many other robots could be there first. An
    empty slot, a slot no other robot could take, and every slot of a robot not ``wanted`` (R, n)
    read -inf and 0."""
    n_sites, n, k = offers.shape
    for b in range(n_sites):
        lead[b] = -np.inf
        first[b] = 0
        if not wanted[b].any():
            continue
        own_dist = _path_lengths(pos[b], depots, hx, hy)
        rival_dist = _path_lengths(ends[b], depots, hx, hy)
        for r in range(n):
            if not wanted[b, r]:
                continue
            for j in range(k):
                t = offers[b, r, j]
                if t < 0:
                    continue
                d = offer_depot[b, r, j]
                own = own_dist[r, d] / v[b, r]
                soonest = np.inf
                for q in range(n):
                    if q == r or DOWN[status[b, q]] or block_mass[b, t] > payload_limit[b, q]:
                        continue
                    arrive = ready[b, q] + rival_dist[q, d] / v[b, q]
                    soonest = min(soonest, arrive)
                    first[b, r, j] += arrive < own
                lead[b, r, j] = own - soonest


def remaining(store: SiteStore, rows: np.ndarray) -> np.ndarray:
    """(R, n) estimated seconds until each robot's current task, errand or wait ends at the sites
    at ``rows`` (0 without any; :func:`_remaining`)."""
    cfg, lay = store.scenario.cfg, store.scenario.layout
    out = np.empty(store.status[rows].shape)
    _remaining_all(
        store.status[rows], store.timer_end[rows], store.clock[rows], store.pos[rows], store.task[rows],
        store.depot[rows], store.pose[rows], store.charger[rows], lay.depots, lay.poses, lay.chargers,
        lay.depot_pose_dist, store.scenario.block_z, store.max_speed[rows], cfg.task.pick_time,
        cfg.task.place_time, cfg.task.lift_time_per_layer, out,
    )
    return out


def rival_leads(store: SiteStore, rows: np.ndarray, ready: np.ndarray,
                wanted: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per robot and candidate slot of the sites at ``rows`` (R, n, K): the seconds by which the
    soonest rival (another robot that is up and can lift the slot's block) could reach the slot's
    depot before this robot, from when (``ready``, :func:`remaining`) and where its errand ends
    (-inf when there is no rival or no offer), and how many rivals could be there first. Only for
    the robots ``wanted`` (R, n; all when None): the others read -inf and 0."""
    lay = store.scenario.layout
    pos, status = store.pos[rows], store.status[rows]
    ends = lay.errand_ends(status, store.pose[rows], store.charger[rows], pos)
    offers = store.offers[rows]
    lead = np.empty(offers.shape)
    first = np.empty(offers.shape, dtype=np.int64)
    wanted = np.ones(status.shape, dtype=bool) if wanted is None else wanted
    _rival_leads(pos, offers, store.offer_depot[rows], status, ready, ends, lay.depots, store.block_mass[rows],
                 store.payload_limit[rows], store.max_speed[rows], *lay.keepout, wanted, lead, first)
    return lead, first
