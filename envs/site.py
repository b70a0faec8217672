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
from typing import Sequence

import numpy as np
import pymunk

from .bodies import RobotBodies
from .codes import DOWN, EVENT_NAMES, IDLING, MOVING, N_STATUS, STATUS_NAMES, WORKING, ActionLayout, BlockState, Status
from .config import ConfigError, SiteConfig
from .faults import FaultSchedule, draw_schedule
from .kernels import EPS as _EPS
from .layout import SiteLayout
from .offers import compute_offers, critical_energy
from .physics import advance
from .store import GLOBAL_HEAD, SiteStore
from .structure import Structure, load_structure

__all__ = [
    "DOWN", "EVENT_NAMES", "IDLING", "MOVING", "N_STATUS", "STATUS_NAMES", "WORKING",
    "ActionLayout", "BlockState", "Site", "Status", "action_masks", "step_sites",
]

SERVICE_RADIUS = 1.5  # a robot this close to a depot or charger joins its queue (m)


def action_masks(store: SiteStore, rows: Sequence[int] | np.ndarray) -> np.ndarray:
    """(len(rows), n, K+3) bool: the legal actions of every robot of the sites at ``rows``."""
    cfg = store.cfg
    act = store.actions
    deciding = store.status[rows] == Status.IDLE
    battery = store.battery[rows]
    critical = battery < critical_energy(store, store.pos[rows])
    mask = np.zeros((*deciding.shape, act.n), dtype=bool)
    mask[..., : act.k] = store.offer_valid[rows] & deciding[..., None]
    mask[..., act.wait] = deciding & ~critical
    mask[..., act.recharge] = deciding & (battery < 0.98 * cfg.robot.battery_capacity)
    mask[..., act.cont] = ~deciding
    mask[..., act.wait] |= deciding & ~mask.any(axis=-1)
    return mask


def step_sites(store: SiteStore, rows: Sequence[int] | np.ndarray, actions: np.ndarray) -> list[dict[str, np.ndarray]]:
    """Apply ``actions[i]`` (one per robot) to the site at ``rows[i]`` and advance all of them to
    their next decision epochs in one lock-step pass; return each site's event counters. Actions
    are checked against the masks of the last reset or step, the ones the agents were given."""
    rows = np.asarray(rows, dtype=np.int64)
    sites = [store.sites[b] for b in rows]
    act = store.actions
    mask = store.mask[rows]
    actions = np.asarray(actions, dtype=np.int64).reshape(mask.shape[:2])
    legal = np.take_along_axis(mask, np.clip(actions, 0, act.n - 1)[..., None], axis=-1)[..., 0]
    legal &= (actions >= 0) & (actions < act.n)
    fallback = np.where(store.status[rows] == Status.IDLE, np.where(mask[..., act.wait], act.wait, act.recharge), act.cont)
    actions = np.where(legal, actions, fallback)
    invalid = (~legal).sum(axis=1).tolist()
    for site, a, bad in zip(sites, actions, invalid):
        site.begin_step(a, bad)
    advance(store, rows[~(store.status[rows] == Status.IDLE).any(axis=1)])
    events = [site.end_step() for site in sites]
    compute_offers(store, rows)
    store.mask[rows] = action_masks(store, rows)
    return events


class Site:
    """One construction site. ``reset(seed)`` then ``step(actions)`` until ``terminated`` or
    ``truncated``. All robot state lives in numpy arrays indexed by robot id: views of row ``row``
    of a :class:`~arl.envs.store.SiteStore` shared with other sites (its own one-row store when
    none is given)."""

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
        store.sites[row] = self
        self.structure = store.structure
        self.layout: SiteLayout = store.layout
        for name, view in store.row(row).items():
            setattr(self, name, view)
        self.n = cfg.n_robots
        self.k = cfg.decision.n_candidates
        self.actions: ActionLayout = store.actions
        s = self.structure
        self.n_blocks = s.n_blocks
        self.block_z = store.block_z
        self.above = np.full(self.n_blocks, -1, dtype=np.int64)
        has_support = s.support >= 0
        self.above[s.support[has_support]] = np.flatnonzero(has_support)
        index = {tuple(c): i for i, c in enumerate(s.cells.tolist())}
        self.neighbours = [
            [index[n] for n in ((x + 1, y, z), (x - 1, y, z), (x, y + 1, z), (x, y - 1, z)) if n in index]
            for x, y, z in s.cells.tolist()
        ]
        self.block_column, self.column_xy = store.block_column, store.column_xy
        self.lift_energy = store.lift_energy
        bins = cfg.obs.n_layer_bins
        self._layer_bin = np.minimum(self.block_z, bins - 1)  # layers beyond the bins merge into the last
        self._bin_total = np.bincount(self._layer_bin, minlength=bins).astype(float)
        self.time_limit = cfg.episode.time_limit or cfg.episode.time_limit_factor * self.completion_lower_bound()
        store.time_limit[row] = self.time_limit

    # ------------------------------------------------------------------ scalars kept in the store
    @property
    def time(self) -> float:
        """Simulated seconds since reset."""
        return float(self.store.clock[self.row])

    @time.setter
    def time(self, value: float) -> None:
        self.store.clock[self.row] = value

    @property
    def n_placed(self) -> int:
        return int(self.store.placed[self.row])

    @n_placed.setter
    def n_placed(self, value: int) -> None:
        self.store.placed[self.row] = value

    @property
    def _next_broadcast(self) -> float:
        return float(self.store.next_broadcast[self.row])

    @_next_broadcast.setter
    def _next_broadcast(self, value: float) -> None:
        self.store.next_broadcast[self.row] = value

    # ------------------------------------------------------------------ bounds
    def completion_lower_bound(self) -> float:
        """A simple lower bound on completion time (s), used to fix the episode time limit.

        The largest of: (1) total per-block work -- shortest carry from a depot that stocks the
        block, at full speed, picking, placing and lifting -- shared perfectly among all robots;
        (2) depot throughput: all picks spread evenly over the depots, or the picks only one depot
        stocks, whichever is larger, served on all of a depot's slots in parallel;
        (3) the tallest column, built in sequence.
        """
        cfg, lay = self.cfg, self.layout
        handling = cfg.task.pick_time + cfg.task.place_time + self.block_z * cfg.task.lift_time_per_layer
        per_block = lay.carry_dist.min(axis=0) / cfg.robot.max_speed + handling
        work = per_block.sum() / self.n
        only_here = lay.supply & (lay.supply.sum(axis=0) == 1)[None, :]
        picks = max(self.n_blocks / cfg.site.n_depots, float(only_here.sum(axis=1).max()))
        depot = picks * cfg.task.pick_time / cfg.site.depot_capacity
        chain = np.bincount(self.block_column, weights=per_block).max()
        return float(max(work, depot, chain))

    # ------------------------------------------------------------------ reset
    def reset(self, seed: int | None = None) -> None:
        """Start a new episode: fresh world, robots at random free spots, faults drawn."""
        seeds = np.random.SeedSequence(seed).spawn(4)
        self.rng_init, self.rng_fault, self.rng_comm, self.rng_noise = (np.random.default_rng(x) for x in seeds)
        cfg = self.cfg
        n = self.n
        for name, view in self.store.row(self.row).items():
            view[...] = 0
        self.time = 0.0
        self.n_placed = 0
        self.block_state[:] = np.where(self.structure.support < 0, BlockState.OPEN, BlockState.LOCKED)
        self.block_owner = np.full(self.n_blocks, -1, dtype=np.int64)
        self._stab_num = 0.0
        self._stab_den = 0.0
        self.bin_placed = np.zeros(cfg.obs.n_layer_bins)

        self.status[:] = Status.IDLE
        for name in ("task", "depot", "charger", "pose"):
            getattr(self, name)[:] = -1
        self.timer_end[:] = np.inf
        self.battery[:] = cfg.robot.battery_capacity
        self.mass[:] = cfg.robot.mass
        self.gave_up = 0
        self.sidestep_until[:] = -np.inf
        self.side_sign[:] = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
        self.paths: list[list[np.ndarray]] = [[] for _ in range(n)]
        self.total_conflicts = 0
        self.invalid_actions = 0
        self.depot_queue: list[list[int]] = [[] for _ in range(cfg.site.n_depots)]
        self.charger_queue: list[list[int]] = [[] for _ in range(cfg.site.n_chargers)]
        self.pose_users = np.zeros(len(self.layout.poses), dtype=np.int64)

        self._build_world()
        self.faults: FaultSchedule = draw_schedule(cfg.faults, n, self.time_limit, self.rng_fault)
        self._fault_events = self.faults.events()
        self._fault_i = 0
        self._sync_next_fault()
        self._next_broadcast = 0.0
        self._process_broadcasts()
        self._step_events = self._zero_events()
        self._compute_offers()
        self.refresh_mask()

    def refresh_mask(self) -> None:
        """Recompute the legal actions from the current state. Steps check actions against the
        mask of the last reset or step (what the agents saw), so a caller that changes robot state
        directly (a test, a scripted scenario) calls this before the next step."""
        self.mask[:] = action_masks(self.store, [self.row])[0]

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
        for xy in positions:
            body = pymunk.Body(cfg.robot.mass, math.inf)
            body.position = (float(xy[0]), float(xy[1]))
            shape = pymunk.Circle(body, cfg.robot.radius)
            shape.friction = 0.0
            shape.elasticity = 0.0
            self.space.add(body, shape)
            self.bodies.append(body)
        self.markers: dict[int, pymunk.Shape] = {}
        self.robot_bodies = RobotBodies(self.space, self.bodies, self.store.worlds, self.row)
        self.pos[:] = positions
        self.vel[:] = 0.0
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
        return self.n_placed == self.n_blocks

    @property
    def truncated(self) -> bool:
        return not self.terminated and self.time >= self.time_limit - _EPS

    @property
    def needs_decision(self) -> np.ndarray:
        return self.status == Status.IDLE

    @property
    def carrying(self) -> np.ndarray:
        """(n,) bool: robots with a block on board."""
        return self.carry

    @property
    def global_size(self) -> int:
        return GLOBAL_HEAD + self.cfg.obs.n_layer_bins

    def stability(self) -> float:
        """Structural integrity score in [0, 1]: the share of the target's lateral bonds of placed
        blocks whose neighbour is placed too (1 for an empty or fully interlocked structure)."""
        return 1.0 if self._stab_den == 0 else self._stab_num / self._stab_den

    def global_vector(self) -> np.ndarray:
        """True global progress: placed share, stability, remaining share, active robots share,
        elapsed share of the time limit, per-layer progress."""
        out = np.zeros(GLOBAL_HEAD + len(self.bin_placed))
        placed = self.n_placed / self.n_blocks
        out[:GLOBAL_HEAD] = placed, self.stability(), 1.0 - placed, float((~DOWN[self.status]).mean()), self.time / self.time_limit
        np.divide(self.bin_placed, self._bin_total, out=out[GLOBAL_HEAD:], where=self._bin_total > 0)
        return out

    # ------------------------------------------------------------------ masks and offers
    def action_mask(self) -> np.ndarray:
        """(n, K+3) bool: legal actions per robot."""
        return action_masks(self.store, [self.row])[0]

    def available_tasks(self) -> np.ndarray:
        return np.flatnonzero(self.block_state == BlockState.OPEN)

    def _compute_offers(self) -> None:
        compute_offers(self.store, [self.row])

    # ------------------------------------------------------------------ step
    def _zero_events(self) -> dict[str, np.ndarray]:
        return {name: np.zeros(self.n) for name in EVENT_NAMES}

    def step(self, actions: np.ndarray) -> dict[str, np.ndarray]:
        """Apply one action per robot, advance to the next decision epoch, return event counters."""
        return step_sites(self.store, [self.row], np.asarray(actions)[None])[0]

    def begin_step(self, actions: np.ndarray, invalid: int) -> None:
        """First half of a step (see :func:`step_sites`): apply the actions, already made legal
        (``invalid`` of them were not and were replaced by a wait, recharge or continue)."""
        self._step_events = self._zero_events()
        self._energy0 = self.energy.sum(axis=1)
        self._placed0 = self.n_placed
        self._t0 = self.time
        self.invalid_actions += invalid
        self._apply_actions(actions)

    def end_step(self) -> dict[str, np.ndarray]:
        """Second half of a step, after the physics advanced: the step's event counters."""
        ev = self._step_events
        ev["elapsed"][:] = self.time - self._t0
        ev["energy"][:] = self.energy.sum(axis=1) - self._energy0
        ev["team_progress"][:] = (self.n_placed - self._placed0) / self.n_blocks
        return ev

    def _apply_actions(self, actions: np.ndarray) -> None:
        deciding = np.flatnonzero(self.needs_decision)
        claims: dict[int, list[int]] = {}
        for r in deciding:
            a = int(actions[r])
            if a < self.k:
                claims.setdefault(int(self.offers[r, a]), []).append(int(r))
            elif a == self.actions.wait:
                self.status[r] = Status.WAITING
                self.timer_end[r] = self.time + self.cfg.task.wait_time
            elif a == self.actions.recharge:
                self._start_recharge(int(r))
        slot_of = {int(r): int(actions[r]) for r in deciding}
        for task, robots in claims.items():
            if self.cfg.decision.tie_break == "eta":
                robots.sort(key=lambda r: (self.offer_eta[r, slot_of[r]], r))
            winner, losers = robots[0], robots[1:]
            for r in losers:
                self._step_events["conflicts"][r] += 1
                self.total_conflicts += 1
            self._claim(winner, task, int(self.offer_depot[winner, slot_of[winner]]))

    def _claim(self, r: int, task: int, depot: int) -> None:
        lay = self.layout
        self.block_state[task] = BlockState.CLAIMED
        self.block_owner[task] = r
        self.task[r] = task
        self.depot[r] = depot
        self.depot_load[depot] += 1
        reach = np.flatnonzero(lay.pose_reach[task])
        order = np.lexsort((lay.depot_pose_dist[depot, reach], self.pose_users[reach]))
        self.pose[r] = reach[order[0]]
        self.pose_users[self.pose[r]] += 1
        self._drive(r, Status.TO_DEPOT, lay.depots[depot], SERVICE_RADIUS)

    def _start_recharge(self, r: int) -> None:
        lay = self.layout
        dist = lay.path_lengths(self.pos[r], lay.chargers)[0]
        typical = 0.5 * self.cfg.robot.battery_capacity / self.cfg.site.charge_power
        cost = dist / self.cfg.robot.max_speed + self.charger_load * typical / self.cfg.site.charger_capacity
        c = int(cost.argmin())
        self.charger[r] = c
        self.charger_load[c] += 1
        self._drive(r, Status.TO_CHARGER, lay.chargers[c], SERVICE_RADIUS)

    def _drive(self, r: int, status: int, goal: np.ndarray, radius: float) -> None:
        """Send robot ``r`` along the shortest path to ``goal``; it arrives within ``radius``."""
        self.status[r] = status
        self.paths[r] = self.layout.path(self.pos[r].copy(), np.asarray(goal, dtype=float))
        self.goal[r] = goal
        self.goal_radius[r] = radius
        self._set_waypoint(r)
        self.stall_time[r] = 0.0
        self.pose_stall[r] = 0.0
        self.errand_stall[r] = 0.0

    def _set_waypoint(self, r: int) -> None:
        path = self.paths[r]
        self.waypoint[r] = path[0]
        self.waypoint_rest[r] = sum(float(np.linalg.norm(b - a)) for a, b in zip(path, path[1:]))
        self.has_more[r] = len(path) > 1


    # ------------------------------------------------------------------ called by physics.advance
    def next_waypoint(self, r: int) -> None:
        """Robot ``r`` passed its intermediate waypoint: head for the next one."""
        self.paths[r].pop(0)
        self._set_waypoint(r)

    def handle_arrivals(self, arrived: np.ndarray, give_up: np.ndarray) -> None:
        """Robots that reached their goal start their next phase; robots stalled too long on one
        errand give it up (the task became impossible) and need a decision."""
        for r in arrived:
            self._arrive(int(r))
        for r in give_up:
            self._give_up(int(r))

    def check_battery(self) -> None:
        """Clamp batteries to [0, capacity]; a robot whose battery ran out is dead."""
        np.clip(self.battery, 0.0, self.cfg.robot.battery_capacity, out=self.battery)
        for r in np.flatnonzero((self.battery <= 0.0) & ~DOWN[self.status]):
            self._take_down(int(r), Status.DEAD)

    def _give_up(self, r: int) -> None:
        self._abandon(r, Status.IDLE)
        self.gave_up += 1

    def _abandon(self, r: int, status: int) -> None:
        """Drop whatever the robot was doing (its task reopens, its charger slot frees) and stop."""
        self._release_task(r)
        if self.charger[r] >= 0:
            self._leave_charger(r)
        self._stop(r, status)
        self.timer_end[r] = np.inf

    def _arrive(self, r: int) -> None:
        st = self.status[r]
        if st == Status.TO_DEPOT:
            self._join_queue(r, self.depot_queue[self.depot[r]], Status.QUEUE_DEPOT)
            self._serve_depot(int(self.depot[r]))
        elif st == Status.TO_CHARGER:
            self._join_queue(r, self.charger_queue[self.charger[r]], Status.QUEUE_CHARGER)
            self._serve_charger(int(self.charger[r]))
        else:
            self._stop(r, Status.PLACING)
            task = self.cfg.task
            t = self.task[r]
            self.timer_end[r] = self.time + task.place_time + self.block_z[t] * task.lift_time_per_layer
            lift = self.lift_energy[t]
            self.energy[r, 2] += lift
            self.battery[r] -= lift
            if self.battery[r] <= 0.0:
                self.check_battery()

    def _stop(self, r: int, status: int) -> None:
        self.status[r] = status
        self.paths[r] = []
        self.vel[r] = 0.0
        self.bodies[r].velocity = (0.0, 0.0)

    def _join_queue(self, r: int, queue: list[int], status: int) -> None:
        self._stop(r, status)
        queue.append(r)

    def _serve_depot(self, d: int) -> None:
        for r in self.depot_queue[d][: self.cfg.site.depot_capacity]:
            if self.status[r] == Status.QUEUE_DEPOT:
                self.status[r] = Status.PICKING
                self.timer_end[r] = self.time + self.cfg.task.pick_time

    def _serve_charger(self, c: int) -> None:
        cfg = self.cfg
        for r in self.charger_queue[c][: cfg.site.charger_capacity]:
            if self.status[r] == Status.QUEUE_CHARGER:
                self.status[r] = Status.CHARGING
                rate = cfg.site.charge_power - cfg.energy.idle_power
                self.timer_end[r] = self.time + (cfg.robot.battery_capacity - self.battery[r]) / rate

    def process_timers(self) -> None:
        """Fire what is due now: faults, broadcasts, and the timers of timed phases."""
        self._process_faults()
        self._process_broadcasts()
        due = np.flatnonzero(self.timer_end <= self.time + _EPS)
        for r in due:
            r = int(r)
            self.timer_end[r] = np.inf
            st = self.status[r]
            if st == Status.PICKING:
                self._finish_pick(r)
            elif st == Status.PLACING:
                self._finish_place(r)
            elif st == Status.CHARGING:
                self._leave_charger(r)
                self.battery[r] = self.cfg.robot.battery_capacity
                self.status[r] = Status.IDLE
            elif st == Status.WAITING:
                self.status[r] = Status.IDLE

    def _finish_pick(self, r: int) -> None:
        d = int(self.depot[r])
        self.depot_queue[d].remove(r)
        self.depot_load[d] -= 1
        self.depot[r] = -1
        self.block_state[self.task[r]] = BlockState.CARRIED
        self._drive(r, Status.TO_SITE, self.layout.poses[self.pose[r]], 2 * self.cfg.physics.arrive_radius)
        self.carry[r] = True
        self.mass[r] += self.structure.block_mass
        self._serve_depot(d)

    def _finish_place(self, r: int) -> None:
        t = int(self.task[r])
        self.block_state[t] = BlockState.PLACED
        self.n_placed += 1
        self.bin_placed[self._layer_bin[t]] += 1
        col = self.block_column[t]
        self.column_top[col] = self.layout.block_height[t]
        placed_nb = sum(1 for j in self.neighbours[t] if self.block_state[j] == BlockState.PLACED)
        self._stab_num += 2 * placed_nb
        self._stab_den += len(self.neighbours[t])
        up = self.above[t]
        if up >= 0:
            self.block_state[up] = BlockState.OPEN
        if self.block_z[t] == 0:
            self._add_block_shape(t)
        self._step_events["tasks_completed"][r] += 1
        self._step_events["progress"][r] += 1.0 / self.n_blocks
        self.pose_users[self.pose[r]] -= 1
        self._unload(r)
        self.status[r] = Status.IDLE

    def _add_block_shape(self, t: int) -> None:
        half = self.structure.block_size / 2
        x, y = self.layout.block_xy[t]
        box = pymunk.Poly(self.space.static_body, [(x - half, y - half), (x + half, y - half), (x + half, y + half), (x - half, y + half)])
        box.friction = 0.0
        self.space.add(box)

    def _leave_charger(self, r: int) -> None:
        c = int(self.charger[r])
        if r in self.charger_queue[c]:
            self.charger_queue[c].remove(r)
        self.charger_load[c] -= 1
        self.charger[r] = -1
        self._serve_charger(c)

    def _unload(self, r: int) -> None:
        self.task[r] = -1
        self.pose[r] = -1
        self.carry[r] = False
        self.mass[r] = self.cfg.robot.mass

    def _release_task(self, r: int) -> None:
        """Give a robot's task back: the block (dropped or never fetched) is open again."""
        t = int(self.task[r])
        if t < 0:
            return
        self.block_state[t] = BlockState.OPEN
        self.block_owner[t] = -1
        self.pose_users[self.pose[r]] -= 1
        self._unload(r)
        d = int(self.depot[r])
        if d >= 0:
            if r in self.depot_queue[d]:
                self.depot_queue[d].remove(r)
            self.depot_load[d] -= 1
            self.depot[r] = -1
            self._serve_depot(d)

    def _take_down(self, r: int, status: int) -> None:
        if DOWN[self.status[r]]:  # a robot under repair that now fails for good
            self.status[r] = max(self.status[r], status)
            return
        self._abandon(r, status)
        self._freeze(r)

    def _freeze(self, r: int) -> None:
        """Take a down robot's body out of the world and leave a static obstacle in its place:
        it cannot move or be pushed, and the bodies still simulated are only the working ones."""
        body = self.bodies[r]
        shape = next(iter(body.shapes))
        self.space.remove(body, shape)
        marker = pymunk.Circle(self.space.static_body, self.cfg.robot.radius, offset=tuple(self.pos[r]))
        marker.friction = 0.0
        self.space.add(marker)
        self.markers[r] = marker
        self.robot_bodies.refresh()

    def _unfreeze(self, r: int) -> None:
        self.space.remove(self.markers.pop(r))
        body = self.bodies[r]
        body.position = tuple(self.pos[r])
        body.velocity = (0.0, 0.0)
        self.space.add(body, *body.shapes)
        self.robot_bodies.refresh()

    def _process_faults(self) -> None:
        while self._fault_i < len(self._fault_events) and self._fault_events[self._fault_i][0] <= self.time + _EPS:
            _, r, kind = self._fault_events[self._fault_i]
            self._fault_i += 1
            if self.status[r] == Status.DEAD:
                continue
            if kind == "repair":
                if self.status[r] == Status.FAILED:
                    self._unfreeze(r)
                    self.status[r] = Status.IDLE
            else:
                self._take_down(r, Status.DEAD if kind == "die" else Status.FAILED)
        self._sync_next_fault()

    def _sync_next_fault(self) -> None:
        events, i = self._fault_events, self._fault_i
        self.store.next_fault[self.row] = events[i][0] if i < len(events) else np.inf

    def _process_broadcasts(self) -> None:
        while self._next_broadcast <= self.time + _EPS:
            heard = self.rng_comm.random(self.n) >= self.cfg.faults.comm_dropout
            heard &= ~DOWN[self.status]
            if self._next_broadcast == 0.0:
                heard[:] = True
            vec = self.global_vector()
            self.snapshot[heard] = vec
            self.snapshot_time[heard] = self.time
            self._next_broadcast += self.cfg.obs.broadcast_period

    # ------------------------------------------------------------------ metrics
    def block_counts(self) -> dict[str, int]:
        """Blocks per state: placed, open (unplaced and not on a robot), in_transit."""
        placed = int((self.block_state == BlockState.PLACED).sum())
        transit = int((self.block_state == BlockState.CARRIED).sum())
        return {"placed": placed, "open": self.n_blocks - placed - transit, "in_transit": transit}

    def episode_metrics(self) -> dict[str, float]:
        """Episode-level figures so far (TCT only meaningful when the structure is complete)."""
        work_time, idle_time, down_time = self.phase_time.T
        alive_time = np.maximum(self.time - down_time, _EPS)
        return {
            "time": self.time,
            "success": float(self.terminated),
            "tct": self.time if self.terminated else float("nan"),
            "energy": float(self.energy.sum()),
            "energy_motion": float(self.energy[:, 0].sum()),
            "energy_idle": float(self.energy[:, 1].sum()),
            "energy_lift": float(self.energy[:, 2].sum()),
            "blocks_placed": float(self.n_placed),
            "blocks_total": float(self.n_blocks),
            "conflicts": float(self.total_conflicts),
            "invalid_actions": float(self.invalid_actions),
            "gave_up": float(self.gave_up),
            "utilization": float((work_time / alive_time).mean()),
            "idle_fraction": float((idle_time / alive_time).mean()),
            "downtime_share": float((down_time / max(self.time, _EPS)).mean()),
            "time_limit": self.time_limit,
        }
