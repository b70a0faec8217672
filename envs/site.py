"""The construction site: pymunk world, robots, tasks, energy, faults and decision epochs.

This is the simulation core. It knows nothing about torch, observations or rewards: it advances
the world between decision epochs (a semi-MDP) and reports per-robot event counters from which
observations and rewards are computed elsewhere.

Action protocol (per robot, ``n_actions = K + 3``):
  ``0..K-1`` accept offered candidate slot k; ``K`` wait (reject all for ``task.wait_time`` s);
  ``K+1`` go recharge; ``K+2`` continue (the only legal action of a busy or failed robot); the
  layout is :class:`~arl.envs.codes.ActionLayout`. An illegal action is treated as *wait* (as
  *recharge* where waiting is not allowed) for a deciding robot and *continue* otherwise, and counted.
Tie-break: when several robots accept the same task in one epoch, the one with the lowest
estimated completion time wins (``decision.tie_break: eta``; ties and ``index`` -> lowest robot
index); each loser gets a conflict event and decides again at once, with fresh offers.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
import pymunk

from .bodies import RobotBodies
from .codes import DOWN, EVENT_NAMES, IDLING, MOVING, N_STATUS, STATUS_NAMES, WORKING, ActionLayout, BlockState, Event, Status
from .config import ConfigError, SiteConfig
from .faults import FaultSchedule, draw_schedule
from .foresight import LEAD_HORIZON, remaining, rival_leads
from .jit import length
from .kernels import EPS as _EPS
from .layout import SiteLayout
from .masks import refresh_masks
from .offers import compute_offers
from .physics import advance
from .scenario import Scenario
from .state import SiteState
from .store import SiteStore, global_vectors
from .structure import Structure, load_structure

__all__ = [
    "DOWN", "EVENT_NAMES", "IDLING", "MOVING", "N_STATUS", "STATUS_NAMES", "WORKING",
    "ActionLayout", "BlockState", "Site", "Status", "episode_ends", "step_sites",
]

SERVICE_RADIUS = 1.5  # a robot this close to a depot or charger joins its queue (m)


def step_sites(
    store: SiteStore, sites: Sequence[Site] | Mapping[int, Site], rows: Sequence[int] | np.ndarray, actions: np.ndarray
) -> np.ndarray:
    """Apply ``actions[i]`` (one per robot) to the site at ``rows[i]`` and advance all of them to
    their next decision epochs in one lock-step pass; return the sites' event counters,
    ``(len(rows), len(EVENT_NAMES), n_robots)`` (each site's ``events`` are views of its row).
    ``sites[b]`` is the site of store row ``b``. Actions are checked against the masks of the
    last reset or step, the ones the agents were given."""
    rows = np.asarray(rows, dtype=np.int64)
    act = store.scenario.actions
    mask = store.mask[rows]
    actions = np.asarray(actions, dtype=np.int64).reshape(mask.shape[:2])
    legal = np.take_along_axis(mask, np.clip(actions, 0, act.n - 1)[..., None], axis=-1)[..., 0]
    legal &= (actions >= 0) & (actions < act.n)
    deciding = store.status[rows] == Status.IDLE
    fallback = np.where(deciding, np.where(mask[..., act.wait], act.wait, act.recharge), act.cont)
    actions = np.where(legal, actions, fallback)
    store.invalid_actions[rows] += (~legal).sum(axis=1)
    counters = np.zeros((len(rows), len(EVENT_NAMES), store.status.shape[1]))
    energy0, placed0, clock0 = store.energy[rows].sum(axis=2), store.placed[rows], store.clock[rows]
    for b, c in zip(rows.tolist(), counters):
        sites[b].events = dict(zip(EVENT_NAMES, c))
    tasked = deciding & ((actions < act.k) | (actions == act.recharge))
    busy = tasked.any(axis=1).nonzero()[0]
    claiming = tasked[busy] & (actions[busy] < act.k)
    lead = -rival_leads(store, rows[busy], remaining(store, rows[busy]), claiming)[0]  # own leads, before the waits
    waiting = deciding & (actions == act.wait)  # waits touch nothing a claim or recharge reads
    wb, wr = waiting.nonzero()
    store.status[rows[wb], wr] = Status.WAITING
    store.timer_end[rows[wb], wr] = store.clock[rows[wb]] + store.scenario.cfg.task.wait_time
    for i, own_lead in zip(busy.tolist(), lead):
        sites[int(rows[i])].apply_actions(actions[i], tasked[i].nonzero()[0].tolist(), own_lead)
    advance(store, sites, rows[~(store.status[rows] == Status.IDLE).any(axis=1)])
    column = EVENT_NAMES.index
    counters[:, column(Event.ELAPSED)] = (store.clock[rows] - clock0)[:, None]
    counters[:, column(Event.ENERGY)] = store.energy[rows].sum(axis=2) - energy0
    counters[:, column(Event.TEAM_PROGRESS)] = ((store.placed[rows] - placed0) / store.scenario.n_blocks)[:, None]
    compute_offers(store, rows)
    refresh_masks(store, rows)
    return counters


def episode_ends(store: SiteStore, rows: int | Sequence[int] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(terminated, truncated) of the sites at ``rows``: the structure is complete; the time limit
    was hit before."""
    terminated = store.placed[rows] == store.scenario.n_blocks
    return terminated, ~terminated & (store.clock[rows] >= store.time_limit[rows] - _EPS)


class Site:
    """One construction site. ``reset(seed)`` then ``step(actions)`` until ``terminated`` or
    ``truncated``.

    Its arrays are ``state`` (:class:`~arl.envs.state.SiteState`, every field declared in
    :mod:`arl.envs.state`): views of row ``row`` of a :class:`~arl.envs.store.SiteStore` shared
    with other sites (its own one-row store when none is given), written in place. Its static part
    is the store's ``scenario``. Outside arrays a site keeps only what the event logic needs as
    Python objects: the pymunk world (``space``, ``bodies``, ``markers``, ``robot_bodies``), each
    robot's remaining waypoints (``paths``), the depot and charger queues, the fault schedule and
    its cursor, the delivery cursor, the random streams of the episode (``rng_init``,
    ``rng_fault``, ``rng_comm``, ``rng_noise``), and the current step's event counters (``events``: name -> (n,) array).
    """

    def __init__(self, cfg: SiteConfig, structure: Structure | None = None, store: SiteStore | None = None, row: int = 0) -> None:
        self.cfg = cfg
        if cfg.site.charge_power <= cfg.energy.idle_power:
            raise ConfigError(
                f"env.site.charge_power: must exceed env.energy.idle_power ({cfg.energy.idle_power} W), "
                f"got {cfg.site.charge_power}"
            )
        if store is None:
            store = SiteStore(cfg, structure if structure is not None else load_structure(cfg.structure), 1)
        self.store, self.row = store, row
        self.state: SiteState = store.row(row)
        self.scenario: Scenario = store.scenario
        self.structure: Structure = self.scenario.structure
        self.layout: SiteLayout = self.scenario.layout
        self.actions: ActionLayout = self.scenario.actions
        self.n = cfg.n_robots
        self.k = self.actions.k
        self.n_blocks = self.structure.n_blocks

    # ------------------------------------------------------------------ scalars kept in the state
    @property
    def time(self) -> float:
        """Simulated seconds since reset."""
        return float(self.state.clock)

    @property
    def n_placed(self) -> int:
        return int(self.state.placed)

    @property
    def time_limit(self) -> float:
        return float(self.state.time_limit)

    # ------------------------------------------------------------------ reset
    def reset(self, seed: int | None = None) -> None:
        """Start a new episode: fresh world, robots at random free spots, faults drawn."""
        seeds = np.random.SeedSequence(seed).spawn(4)
        self.rng_init, self.rng_fault, self.rng_comm, self.rng_noise = (np.random.default_rng(x) for x in seeds)
        cfg, st, n = self.cfg, self.state, self.n
        self.store.clear(self.row)
        st.block_state[:] = np.where(self.structure.support < 0, BlockState.OPEN, BlockState.LOCKED)
        st.battery[:] = st.battery_capacity
        st.mass[:] = st.empty_mass
        st.side_sign[:] = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
        self.paths: list[list[np.ndarray]] = [[] for _ in range(n)]
        self.depot_queue: list[list[int]] = [[] for _ in range(cfg.site.n_depots)]
        self.charger_queue: list[list[int]] = [[] for _ in range(cfg.site.n_chargers)]

        self._build_world()
        self.faults: FaultSchedule = draw_schedule(cfg.faults, n, self.time_limit, self.rng_fault)
        self._fault_events = self.faults.events()
        self._fault_i = 0
        self._sync_next_fault()
        st.depot_stock[:] = self.scenario.deliveries.initial
        self._delivery_i = 0
        self._sync_next_delivery()
        self.broadcast(global_vectors(self.store, [self.row])[0])
        self.events = self._zero_events()
        compute_offers(self.store, [self.row])
        refresh_masks(self.store, [self.row])

    def _build_world(self) -> None:
        cfg = self.cfg
        self.space = pymunk.Space()
        half = cfg.site.size / 2
        corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            wall = pymunk.Segment(self.space.static_body, a, b, 0.05)
            wall.friction = 0.0
            self.space.add(wall)
        nx, ny = self.structure.footprint
        fx, fy = nx * self.structure.block_size / 2, ny * self.structure.block_size / 2
        fence = pymunk.Poly(self.space.static_body, [(-fx, -fy), (fx, -fy), (fx, fy), (-fx, fy)])
        fence.friction = 0.0
        self.space.add(fence)
        positions = self._spawn_positions()
        self.bodies = []
        for xy, mass in zip(positions, self.state.empty_mass.tolist()):
            body = pymunk.Body(mass, math.inf)
            body.position = (float(xy[0]), float(xy[1]))
            shape = pymunk.Circle(body, cfg.robot.radius)
            shape.friction = 0.0
            shape.elasticity = 0.0
            self.space.add(body, shape)
            self.bodies.append(body)
        self.markers: dict[int, pymunk.Shape] = {}
        self.robot_bodies = RobotBodies(self.space, self.bodies, self.store.worlds, self.row)
        self.state.pos[:] = positions
        self.state.vel[:] = 0.0
    def _spawn_positions(self) -> np.ndarray:
        cfg = self.cfg
        hx, hy = self.layout.keepout
        limit = cfg.site.size / 2 - cfg.robot.radius - 0.5
        out: list[np.ndarray] = []
        gap = 2 * cfg.robot.radius + 0.2
        for _ in range(10000 * self.n):
            if len(out) == self.n:
                break
            p = self.rng_init.uniform(-limit, limit, size=2)
            if abs(p[0]) < hx + gap and abs(p[1]) < hy + gap:
                continue
            if all(np.linalg.norm(p - q) >= gap for q in out):
                out.append(p)
        if len(out) < self.n:
            raise ConfigError(f"env.n_robots: {self.n} robots do not fit on a {cfg.site.size} m site")
        return np.array(out)

    # ------------------------------------------------------------------ properties
    @property
    def terminated(self) -> bool:
        return bool(episode_ends(self.store, self.row)[0])

    @property
    def truncated(self) -> bool:
        return bool(episode_ends(self.store, self.row)[1])

    @property
    def needs_decision(self) -> np.ndarray:
        """(n,) bool: robots that choose an action now (idle ones)."""
        return self.state.status == Status.IDLE

    # ------------------------------------------------------------------ step
    def _zero_events(self) -> dict[str, np.ndarray]:
        return {name: np.zeros(self.n) for name in EVENT_NAMES}

    def step(self, actions: np.ndarray) -> dict[str, np.ndarray]:
        """Apply one action per robot, advance to the next decision epoch, return event counters."""
        counters = step_sites(self.store, {self.row: self}, [self.row], np.asarray(actions)[None])[0]
        return dict(zip(EVENT_NAMES, counters))

    def apply_actions(self, actions: np.ndarray, robots: list[int], lead: np.ndarray) -> None:
        """The claims and recharges among ``actions`` (already legal) of the deciding ``robots``,
        in robot order (:func:`step_sites` applies the waits). A task claimed twice goes to the
        first claimant by ``decision.tie_break`` whose depot still has a free block (an earlier
        claim of the epoch may have taken the last one); the others lose the claim (a conflict)
        and decide again. ``lead`` (n, K) is each robot's lead per offer slot over its rivals, as
        the robots saw the site when they decided (:func:`~arl.envs.foresight.rival_leads`); a
        winner keeps the lead of its slot (``claim_lead``)."""
        claims: dict[int, list[int]] = {}
        for r in robots:
            a = int(actions[r])
            if a < self.k:
                claims.setdefault(int(self.state.offers[r, a]), []).append(r)
            else:
                self._start_recharge(r)
        for task, claimants in claims.items():
            if self.cfg.decision.tie_break == "eta":
                claimants.sort(key=lambda r: (self.state.offer_eta[r, actions[r]], r))
            depot = {r: int(self.state.offer_depot[r, actions[r]]) for r in claimants}
            stocked = [r for r in claimants if self.state.depot_stock[depot[r]] > self.state.depot_load[depot[r]]]
            winner = stocked[0] if stocked else -1
            for r in claimants:
                if r != winner:
                    self.events[Event.CONFLICTS][r] += 1
                    self.state.conflicts[...] += 1
            if winner >= 0:
                self._claim(winner, task, depot[winner], lead[winner, actions[winner]])

    def _claim(self, r: int, task: int, depot: int, lead: float) -> None:
        lay = self.layout
        self.state.claims[...] += 1
        self.state.claim_lead[r] = lead
        self.state.block_state[task] = BlockState.CLAIMED
        self.state.block_owner[task] = r
        self.state.task[r] = task
        self.state.depot[r] = depot
        self.state.depot_load[depot] += 1
        reach = np.flatnonzero(lay.pose_reach[task])
        order = np.lexsort((lay.depot_pose_dist[depot, reach], self.state.pose_users[reach]))
        self.state.pose[r] = reach[order[0]]
        self.state.pose_users[self.state.pose[r]] += 1
        self._drive(r, Status.TO_DEPOT, lay.depots[depot], SERVICE_RADIUS)

    def _start_recharge(self, r: int) -> None:
        lay = self.layout
        dist = lay.path_lengths(self.state.pos[r], lay.chargers)[0]
        typical = 0.5 * self.state.battery_capacity[r] / self.cfg.site.charge_power
        cost = dist / self.state.max_speed[r] + self.state.charger_load * typical / self.cfg.site.charger_capacity
        c = int(cost.argmin())
        self.state.charger[r] = c
        self.state.charger_load[c] += 1
        self._drive(r, Status.TO_CHARGER, lay.chargers[c], SERVICE_RADIUS)

    def _drive(self, r: int, status: int, goal: np.ndarray, radius: float) -> None:
        """Send robot ``r`` along the shortest path to ``goal``; it arrives within ``radius``."""
        self.state.status[r] = status
        self.paths[r] = self.layout.path(self.state.pos[r].copy(), np.asarray(goal, dtype=float))
        self.state.goal[r] = goal
        self.state.goal_radius[r] = radius
        self._set_waypoint(r)
        self.state.stall_time[r] = 0.0
        self.state.pose_stall[r] = 0.0
        self.state.errand_stall[r] = 0.0

    def _set_waypoint(self, r: int) -> None:
        path = self.paths[r]
        self.state.waypoint[r] = path[0]
        rest = (length(float(b[0] - a[0]), float(b[1] - a[1])) for a, b in zip(path, path[1:]))  # np.linalg.norm's values
        self.state.waypoint_rest[r] = sum(rest)
        self.state.has_more[r] = len(path) > 1

    # ------------------------------------------------------------------ called by physics.advance
    def next_waypoint(self, r: int) -> None:
        """Robot ``r`` passed its intermediate waypoint: head for the next one."""
        self.paths[r].pop(0)
        self._set_waypoint(r)

    def reroute(self, r: int) -> None:
        """Robot ``r`` stalled (and side-steps): if the straight way to its waypoint now runs into
        the structure (others pushed it off its route, into the band around the footprint), it
        plans its route again from where it is. Without this a robot pushed inside a corner
        waypoint pressed on against the fence until it gave up its errand (issue 10)."""
        st = self.state
        if MOVING[st.status[r]] and self.layout.blocked(st.pos[r], st.waypoint[r], self.cfg.robot.radius):
            self.paths[r] = self.layout.path(st.pos[r].copy(), st.goal[r].copy())
            self._set_waypoint(r)

    def check_battery(self) -> None:
        """Clamp batteries to [0, capacity]; a robot whose battery ran out is dead."""
        np.clip(self.state.battery, 0.0, self.state.battery_capacity, out=self.state.battery)
        for r in np.flatnonzero((self.state.battery <= 0.0) & ~DOWN[self.state.status]):
            self._take_down(int(r), Status.DEAD)

    def give_up(self, r: int) -> None:
        """Robot ``r`` stalled too long on one errand: it gives it up (the task became impossible)
        and needs a decision."""
        self.state.lost_give_up[...] += self._abandon(r, Status.IDLE)
        self.state.gave_up[...] += 1

    def _abandon(self, r: int, status: int) -> bool:
        """Drop whatever the robot was doing (its task reopens, its charger slot frees) and stop;
        return whether it held a task."""
        held = self._release_task(r)
        if self.state.charger[r] >= 0:
            self._leave_charger(r)
        self._stop(r, status)
        self.state.timer_end[r] = np.inf
        return held

    def arrive(self, r: int) -> None:
        """Robot ``r`` reached its goal: it starts its next phase."""
        st = self.state.status[r]
        if st == Status.TO_DEPOT:
            self._join_queue(r, self.depot_queue[self.state.depot[r]], Status.QUEUE_DEPOT)
            self._serve_depot(int(self.state.depot[r]))
        elif st == Status.TO_CHARGER:
            self._join_queue(r, self.charger_queue[self.state.charger[r]], Status.QUEUE_CHARGER)
            self._serve_charger(int(self.state.charger[r]))
        else:
            self._stop(r, Status.PLACING)
            task = self.cfg.task
            t = self.state.task[r]
            self.state.timer_end[r] = self.time + task.place_time + self.scenario.block_z[t] * task.lift_time_per_layer
            lift = self.state.lift_energy[t]
            self.state.energy[r, 2] += lift
            self.state.battery[r] -= lift
            if self.state.battery[r] <= 0.0:
                self.check_battery()

    def _stop(self, r: int, status: int) -> None:
        self.state.status[r] = status
        self.paths[r] = []
        self.state.vel[r] = 0.0  # its body's: the world's next step commands every body's velocity (0 here)

    def _join_queue(self, r: int, queue: list[int], status: int) -> None:
        self._stop(r, status)
        queue.append(r)

    def _serve_depot(self, d: int) -> None:
        for r in self.depot_queue[d][: self.cfg.site.depot_capacity]:
            if self.state.status[r] == Status.QUEUE_DEPOT:
                self.state.status[r] = Status.PICKING
                self.state.timer_end[r] = self.time + self.cfg.task.pick_time

    def _serve_charger(self, c: int) -> None:
        cfg = self.cfg
        for r in self.charger_queue[c][: cfg.site.charger_capacity]:
            if self.state.status[r] == Status.QUEUE_CHARGER:
                self.state.status[r] = Status.CHARGING
                rate = cfg.site.charge_power - cfg.energy.idle_power
                self.state.timer_end[r] = self.time + (self.state.battery_capacity[r] - self.state.battery[r]) / rate

    def process_timers(self) -> None:
        """Fire the timers of timed phases that are due now (after the site's due faults and
        broadcasts)."""
        for r in (self.state.timer_end <= self.time + _EPS).nonzero()[0].tolist():
            self.state.timer_end[r] = np.inf
            st = self.state.status[r]
            if st == Status.PICKING:
                self._finish_pick(r)
            elif st == Status.PLACING:
                self._finish_place(r)
            elif st == Status.CHARGING:
                self._leave_charger(r)
                self.state.battery[r] = self.state.battery_capacity[r]
                self.state.status[r] = Status.IDLE
            elif st == Status.WAITING:
                self.state.status[r] = Status.IDLE

    def _finish_pick(self, r: int) -> None:
        d = int(self.state.depot[r])
        self.depot_queue[d].remove(r)
        self.state.depot_load[d] -= 1
        self.state.depot_stock[d] -= 1
        self.state.depot[r] = -1
        self.state.block_state[self.state.task[r]] = BlockState.CARRIED
        self._drive(r, Status.TO_SITE, self.layout.poses[self.state.pose[r]], 2 * self.cfg.physics.arrive_radius)
        self.state.carry[r] = True
        self.state.mass[r] += self.state.block_mass[self.state.task[r]]
        self._serve_depot(d)

    def _finish_place(self, r: int) -> None:
        st, sc = self.state, self.scenario
        t = int(st.task[r])
        st.block_state[t] = BlockState.PLACED
        st.placed[...] += 1
        st.bin_placed[sc.layer_bin[t]] += 1
        st.column_top[sc.block_column[t]] = self.layout.block_height[t]
        placed_nb = sum(1 for j in sc.neighbours[t] if st.block_state[j] == BlockState.PLACED)
        st.stab_num[...] += 2 * placed_nb
        st.stab_den[...] += len(sc.neighbours[t])
        up = sc.above[t]
        if up >= 0:
            st.block_state[up] = BlockState.OPEN
        if sc.block_z[t] == 0:
            self._add_block_shape(t)
        self.events[Event.TASKS_COMPLETED][r] += 1
        self.events[Event.PROGRESS][r] += 1.0 / self.n_blocks
        self.events[Event.MARGINAL][r] += min(1.0, max(0.0, st.claim_lead[r] / LEAD_HORIZON))
        self.state.pose_users[self.state.pose[r]] -= 1
        self._unload(r)
        self.state.status[r] = Status.IDLE

    def _add_block_shape(self, t: int) -> None:
        half = self.structure.block_size / 2
        x, y = self.layout.block_xy[t]
        box = pymunk.Poly(self.space.static_body, [(x - half, y - half), (x + half, y - half), (x + half, y + half), (x - half, y + half)])
        box.friction = 0.0
        self.space.add(box)

    def _leave_charger(self, r: int) -> None:
        c = int(self.state.charger[r])
        if r in self.charger_queue[c]:
            self.charger_queue[c].remove(r)
        self.state.charger_load[c] -= 1
        self.state.charger[r] = -1
        self._serve_charger(c)

    def _unload(self, r: int) -> None:
        self.state.task[r] = -1
        self.state.claim_lead[r] = 0.0
        self.state.pose[r] = -1
        self.state.carry[r] = False
        self.state.mass[r] = self.state.empty_mass[r]

    def _release_task(self, r: int) -> bool:
        """Give a robot's task back: the block (dropped or never fetched) is open again, and a
        dropped one is back in its depot's stock; return whether it held one."""
        t = int(self.state.task[r])
        if t < 0:
            return False
        if self.state.carry[r]:
            self.state.depot_stock[self.scenario.deliveries.home[t]] += 1
        self.state.block_state[t] = BlockState.OPEN
        self.state.block_owner[t] = -1
        self.state.pose_users[self.state.pose[r]] -= 1
        self._unload(r)
        d = int(self.state.depot[r])
        if d >= 0:
            if r in self.depot_queue[d]:
                self.depot_queue[d].remove(r)
            self.state.depot_load[d] -= 1
            self.state.depot[r] = -1
            self._serve_depot(d)
        return True

    def _take_down(self, r: int, status: int) -> None:
        if DOWN[self.state.status[r]]:  # a robot under repair that now fails for good
            self.state.status[r] = max(self.state.status[r], status)
            return
        self.state.lost_fault[...] += self._abandon(r, status)
        self._freeze(r)

    def _freeze(self, r: int) -> None:
        """Take a down robot's body out of the world and leave a static obstacle in its place:
        it cannot move or be pushed, and the bodies still simulated are only the working ones."""
        body = self.bodies[r]
        shape = next(iter(body.shapes))
        self.space.remove(body, shape)
        marker = pymunk.Circle(self.space.static_body, self.cfg.robot.radius, offset=tuple(self.state.pos[r]))
        marker.friction = 0.0
        self.space.add(marker)
        self.markers[r] = marker
        self.robot_bodies.refresh()

    def _unfreeze(self, r: int) -> None:
        self.space.remove(self.markers.pop(r))
        body = self.bodies[r]
        body.position = tuple(self.state.pos[r])
        body.velocity = (0.0, 0.0)
        self.space.add(body, *body.shapes)
        self.robot_bodies.refresh()

    def process_faults(self) -> None:
        """Apply the fault schedule's events that are due now: failures, repairs, deaths."""
        while self._fault_i < len(self._fault_events) and self._fault_events[self._fault_i][0] <= self.time + _EPS:
            _, r, kind = self._fault_events[self._fault_i]
            self._fault_i += 1
            if self.state.status[r] == Status.DEAD:
                continue
            if kind == "repair":
                if self.state.status[r] == Status.FAILED:
                    self._unfreeze(r)
                    self.state.status[r] = Status.IDLE
            else:
                self._take_down(r, Status.DEAD if kind == "die" else Status.FAILED)
        self._sync_next_fault()

    def process_deliveries(self) -> None:
        """Add the deliveries that are due now to their depots' stock."""
        sched = self.scenario.deliveries
        while self._delivery_i < len(sched.times) and sched.times[self._delivery_i] <= self.time + _EPS:
            self.state.depot_stock[sched.depots[self._delivery_i]] += sched.counts[self._delivery_i]
            self._delivery_i += 1
        self._sync_next_delivery()

    def _sync_next_delivery(self) -> None:
        times, i = self.scenario.deliveries.times, self._delivery_i
        self.state.next_delivery[...] = times[i] if i < len(times) else np.inf

    def _sync_next_fault(self) -> None:
        events, i = self._fault_events, self._fault_i
        self.state.next_fault[...] = events[i][0] if i < len(events) else np.inf

    def broadcast(self, progress: np.ndarray) -> None:
        """Broadcast ``progress``, the site's true global progress now (its row of
        :func:`~arl.envs.store.global_vectors`), to every robot that hears it, as often as is due."""
        st = self.state
        while st.next_broadcast <= self.time + _EPS:
            heard = self.rng_comm.random(self.n) >= self.cfg.faults.comm_dropout
            heard &= ~DOWN[st.status]
            if st.next_broadcast == 0.0:
                heard[:] = True
            st.snapshot[heard] = progress
            st.snapshot_time[heard] = self.time
            st.next_broadcast[...] += self.cfg.obs.broadcast_period

    # ------------------------------------------------------------------ metrics
    def block_counts(self) -> dict[str, int]:
        """Blocks per state: placed, open (unplaced and not on a robot), in_transit."""
        placed = int((self.state.block_state == BlockState.PLACED).sum())
        transit = int((self.state.block_state == BlockState.CARRIED).sum())
        return {"placed": placed, "open": self.n_blocks - placed - transit, "in_transit": transit}

    def episode_metrics(self) -> dict[str, float]:
        """Episode-level figures so far (TCT only meaningful when the structure is complete).

        Every accepted task (``claims``) ends exactly one way: completed (its block placed), lost
        to a fault (its robot went down), given up, or still held (``tasks_held``: at an
        episode's end, the tasks the time limit cut off). ``task_success`` is completed over
        accepted, NaN before any claim. ``lower_bound`` is the scenario's completion-time bound
        (:meth:`~arl.envs.scenario.Scenario.completion_lower_bound`), the unit of ``tct_normalized``."""
        work_time, idle_time, down_time = self.state.phase_time.T
        alive_time = np.maximum(self.time - down_time, _EPS)
        tct = self.time if self.terminated else float("nan")
        claims = int(self.state.claims)
        lower_bound = self.scenario.completion_lower_bound()
        return {
            "time": self.time,
            "success": float(self.terminated),
            "tct": tct,
            "lower_bound": lower_bound,
            "tct_normalized": tct / lower_bound,
            "energy": float(self.state.energy.sum()),
            "energy_motion": float(self.state.energy[:, 0].sum()),
            "energy_idle": float(self.state.energy[:, 1].sum()),
            "energy_lift": float(self.state.energy[:, 2].sum()),
            "blocks_placed": float(self.n_placed),
            "blocks_total": float(self.n_blocks),
            "conflicts": float(self.state.conflicts),
            "invalid_actions": float(self.state.invalid_actions),
            "gave_up": float(self.state.gave_up),
            "claims": float(claims),
            "tasks_completed": float(self.n_placed),
            "tasks_lost_fault": float(self.state.lost_fault),
            "tasks_lost_give_up": float(self.state.lost_give_up),
            "tasks_held": float((self.state.task >= 0).sum()),
            "task_success": self.n_placed / claims if claims else float("nan"),
            "utilization": float((work_time / alive_time).mean()),
            "idle_fraction": float((idle_time / alive_time).mean()),
            "downtime_share": float((down_time / max(self.time, _EPS)).mean()),
            "time_limit": self.time_limit,
        }
