"""The construction site: pymunk world, robots, tasks, energy, faults and decision epochs.

This is the simulation core. It knows nothing about torch, observations or rewards: it advances
the world between decision epochs (a semi-MDP) and reports per-robot event counters from which
observations and rewards are computed elsewhere.

Action protocol (per robot, ``n_actions = K + 3``):
  ``0..K-1`` accept offered candidate slot k; ``K`` wait (reject all for ``task.wait_time`` s);
  ``K+1`` go recharge; ``K+2`` continue (the only legal action of a busy or failed robot).
An illegal action is treated as *wait* for a deciding robot and *continue* otherwise, and counted.
Tie-break: when several robots accept the same task in one epoch, the one with the lowest
estimated completion time wins (``decision.tie_break: eta``; ties and ``index`` -> lowest robot
index); each loser gets a conflict event and decides again at once, with fresh offers.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk
import pymunk.batch as pb

from .config import ConfigError, SiteConfig
from .faults import FaultSchedule, draw_schedule
from .layout import SiteLayout, build_layout
from .structure import Structure, load_structure

SERVICE_RADIUS = 1.5  # a robot this close to a depot or charger joins its queue (m)
_STALL_SPEED = 0.2  # below this share of the commanded speed a moving robot counts as stalled
_STALL_TIME = 1.0  # stalled this long (s) -> side-step for _SIDESTEP_TIME
_SIDESTEP_TIME = 1.0
_SIDESTEP_ANGLE = math.radians(60)
_POSE_STALL_TIME = 2.0  # stalled this long near its pose, a robot places from where it is
_POSE_NEAR = 1.2  # (m)
_ERRAND_TIMEOUT = 30.0  # stalled this long (s) on one errand, a robot gives it up
_WAYPOINT_RADIUS = 0.3  # intermediate waypoints count as passed within this distance (m)
_EPS = 1e-9
_MIN_SUBSTEP = 0.1  # shortest physics substep, as a share of physics.dt


class Status:
    """Robot status codes (plain ints: enum member lookup is too slow for the physics loop)."""

    IDLE = 0  # needs a decision
    TO_DEPOT = 1
    QUEUE_DEPOT = 2
    PICKING = 3
    TO_SITE = 4
    PLACING = 5
    TO_CHARGER = 6
    QUEUE_CHARGER = 7
    CHARGING = 8
    WAITING = 9
    FAILED = 10  # temporarily down, will be repaired
    DEAD = 11  # failed for good, or battery depleted


STATUS_NAMES = tuple(n for n, _ in sorted(((k.lower(), v) for k, v in vars(Status).items() if k.isupper()), key=lambda kv: kv[1]))
N_STATUS = len(STATUS_NAMES)


class BlockState:
    """Block (task) state codes."""

    LOCKED = 0  # its support is not placed yet
    OPEN = 1  # available: supported and nobody has claimed it
    CLAIMED = 2  # a robot is on its way to fetch it
    CARRIED = 3  # on a robot
    PLACED = 4


def _lookup(*codes: int) -> np.ndarray:
    table = np.zeros(N_STATUS, dtype=bool)
    table[list(codes)] = True
    return table


MOVING = _lookup(Status.TO_DEPOT, Status.TO_SITE, Status.TO_CHARGER)
DOWN = _lookup(Status.FAILED, Status.DEAD)
WORKING = _lookup(Status.TO_DEPOT, Status.QUEUE_DEPOT, Status.PICKING, Status.TO_SITE, Status.PLACING)
IDLING = _lookup(Status.IDLE, Status.WAITING)
EVENT_NAMES = ("tasks_completed", "elapsed", "progress", "team_progress", "energy", "conflicts")


class Site:
    """One construction site. ``reset(seed)`` then ``step(actions)`` until ``terminated`` or
    ``truncated``. All robot state lives in numpy arrays indexed by robot id."""

    def __init__(self, cfg: SiteConfig, structure: Structure | None = None) -> None:
        self.cfg = cfg
        self.structure = structure if structure is not None else load_structure(cfg.structure)
        if cfg.site.charge_power <= cfg.energy.idle_power:
            raise ConfigError(
                f"env.site.charge_power: must exceed env.energy.idle_power ({cfg.energy.idle_power} W), "
                f"got {cfg.site.charge_power}"
            )
        self.layout: SiteLayout = build_layout(cfg, self.structure)
        self.n = cfg.n_robots
        self.k = cfg.decision.n_candidates
        self.n_actions = self.k + 3
        self.WAIT, self.RECHARGE, self.CONTINUE = self.k, self.k + 1, self.k + 2
        s = self.structure
        self.n_blocks = s.n_blocks
        self.block_z = s.cells[:, 2].copy()
        self.above = np.full(self.n_blocks, -1, dtype=np.int64)
        has_support = s.support >= 0
        self.above[s.support[has_support]] = np.flatnonzero(has_support)
        index = {tuple(c): i for i, c in enumerate(s.cells.tolist())}
        self.neighbours = [
            [index[n] for n in ((x + 1, y, z), (x - 1, y, z), (x, y + 1, z), (x, y - 1, z)) if n in index]
            for x, y, z in s.cells.tolist()
        ]
        columns = {}
        self.block_column = np.array([columns.setdefault((x, y), len(columns)) for x, y, _ in s.cells.tolist()])
        self.column_xy = np.zeros((len(columns), 2))
        self.column_xy[self.block_column] = self.layout.block_xy
        # lifting a block raises its centre of mass from the ground to its place: m g (z + 1/2) b
        centre = self.layout.block_height - self.structure.block_size / 2
        self.lift_energy = self.structure.block_mass * cfg.energy.gravity * centre / cfg.energy.lift_efficiency
        self.time_limit = cfg.episode.time_limit or cfg.episode.time_limit_factor * self.completion_lower_bound()
        self.substeps = 0  # physics substeps taken over the Site's lifetime (for benchmarks)
        self._flags = pb.BodyFields.POSITION | pb.BodyFields.VELOCITY
        self._buf = pb.Buffer()
        self._vel_buf = pb.Buffer()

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
        self.time = 0.0
        self.block_state = np.where(self.structure.support < 0, BlockState.OPEN, BlockState.LOCKED).astype(np.int64)
        self.block_owner = np.full(self.n_blocks, -1, dtype=np.int64)
        self.column_top = np.zeros(len(self.column_xy))
        self.n_placed = 0
        self._stab_num = 0.0
        self._stab_den = 0.0
        self.layer_placed = np.zeros(self.structure.n_layers, dtype=np.int64)
        self.layer_total = np.bincount(self.block_z, minlength=self.structure.n_layers)

        self.status = np.full(n, Status.IDLE, dtype=np.int64)
        self.task = np.full(n, -1, dtype=np.int64)
        self.depot = np.full(n, -1, dtype=np.int64)
        self.charger = np.full(n, -1, dtype=np.int64)
        self.pose = np.full(n, -1, dtype=np.int64)
        self.timer_end = np.full(n, np.inf)
        self.battery = np.full(n, cfg.robot.battery_capacity)
        self.energy = np.zeros((n, 3))  # motion, idle, lift (J)
        self.carry = np.zeros(n, dtype=bool)
        self.mass = np.full(n, cfg.robot.mass)
        self.goal = np.zeros((n, 2))
        self.goal_radius = np.zeros(n)
        self.waypoint = np.zeros((n, 2))
        self.waypoint_rest = np.zeros(n)
        self.has_more = np.zeros(n, dtype=bool)
        self.stall_time = np.zeros(n)
        self.pose_stall = np.zeros(n)
        self.errand_stall = np.zeros(n)  # stalled seconds on the current errand
        self.gave_up = 0
        self.sidestep_until = np.full(n, -np.inf)
        self.side_sign = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
        self.paths: list[list[np.ndarray]] = [[] for _ in range(n)]
        self.cmd_vel = np.zeros((n, 2))
        self.work_time = np.zeros(n)  # on a task: fetching, queueing at a depot, carrying, placing
        self.idle_time = np.zeros(n)  # waiting for or without a task
        self.down_time = np.zeros(n)
        self.total_conflicts = 0
        self.invalid_actions = 0
        self.depot_queue: list[list[int]] = [[] for _ in range(cfg.site.n_depots)]
        self.depot_load = np.zeros(cfg.site.n_depots, dtype=np.int64)
        self.charger_queue: list[list[int]] = [[] for _ in range(cfg.site.n_chargers)]
        self.charger_load = np.zeros(cfg.site.n_chargers, dtype=np.int64)
        self.pose_users = np.zeros(len(self.layout.poses), dtype=np.int64)

        self._build_world()
        self.faults: FaultSchedule = draw_schedule(cfg.faults, n, self.time_limit, self.rng_fault)
        self._fault_events = self.faults.events()
        self._fault_i = 0
        self._next_broadcast = 0.0
        self.snapshot = np.zeros((n, self.global_size))
        self.snapshot_time = np.zeros(n)
        self._process_broadcasts()
        self._step_events = self._zero_events()
        self._compute_offers()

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
        self._robot_of_id = {body.id: r for r, body in enumerate(self.bodies)}
        self.markers: dict[int, pymunk.Shape] = {}
        self._refresh_order()
        self.pos = positions.copy()
        self.vel = np.zeros((self.n, 2))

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
        return 5 + self.cfg.obs.n_layer_bins

    def stability(self) -> float:
        """Structural integrity score in [0, 1]: the share of the target's lateral bonds of placed
        blocks whose neighbour is placed too (1 for an empty or fully interlocked structure)."""
        return 1.0 if self._stab_den == 0 else self._stab_num / self._stab_den

    def layer_progress(self) -> np.ndarray:
        """Per-layer placed share, binned into ``obs.n_layer_bins`` entries (top bins merge)."""
        bins = self.cfg.obs.n_layer_bins
        idx = np.minimum(np.arange(len(self.layer_total)), bins - 1)
        placed = np.bincount(idx, weights=self.layer_placed, minlength=bins)
        total = np.bincount(idx, weights=self.layer_total, minlength=bins)
        return np.divide(placed, total, out=np.zeros(bins), where=total > 0)

    def global_vector(self) -> np.ndarray:
        """True global progress: placed share, stability, remaining share, active robots share,
        elapsed share of the time limit, per-layer progress."""
        placed = self.n_placed / self.n_blocks
        active = float((~DOWN[self.status]).mean())
        head = [placed, self.stability(), 1.0 - placed, active, self.time / self.time_limit]
        return np.concatenate([np.array(head), self.layer_progress()])

    # ------------------------------------------------------------------ masks and offers
    def action_mask(self) -> np.ndarray:
        """(n, K+3) bool: legal actions per robot."""
        mask = np.zeros((self.n, self.n_actions), dtype=bool)
        deciding = self.needs_decision
        mask[~deciding, self.CONTINUE] = True
        cap = self.cfg.robot.battery_capacity
        critical = self.battery < self._critical_energy()
        mask[deciding, : self.k] = self.offer_valid[deciding]
        mask[deciding, self.WAIT] = ~critical[deciding]
        mask[deciding, self.RECHARGE] = self.battery[deciding] < 0.98 * cap
        stuck = deciding & ~mask.any(axis=1)
        mask[stuck, self.WAIT] = True
        return mask

    def _charger_energy(self, dist: np.ndarray | float) -> np.ndarray:
        cfg = self.cfg
        e = cfg.energy
        rolling = e.rolling_coeff * cfg.robot.mass * e.gravity * np.asarray(dist) / e.drive_efficiency
        return rolling + e.idle_power * np.asarray(dist) / cfg.robot.max_speed

    def _critical_energy(self) -> np.ndarray:
        d = np.linalg.norm(self.pos[:, None, :] - self.layout.chargers[None], axis=-1).min(axis=1)
        return 2 * self.cfg.robot.battery_reserve * self.cfg.robot.battery_capacity + 1.5 * self._charger_energy(d)

    def _depot_costs(self, r: int) -> tuple[np.ndarray, np.ndarray]:
        """Travel distance robot -> each depot and expected queueing delay there."""
        lay = self.layout
        dist = np.array([lay.path_length(self.pos[r], d) for d in lay.depots])
        wait = self.depot_load * self.cfg.task.pick_time / self.cfg.site.depot_capacity
        return dist, wait

    def task_estimates(self, r: int, tasks: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Estimated completion time (s), best depot, and energy needed (J, incl. the way to a
        charger and the reserve) for robot ``r`` doing each of ``tasks``."""
        cfg = self.cfg
        lay = self.layout
        v, a = cfg.robot.max_speed, cfg.robot.max_accel
        dist, wait = self._depot_costs(r)
        carry = lay.carry_dist[:, tasks]
        accel_penalty = v / a  # two legs, each loses v/(2a) accelerating and v/(2a) braking
        total = (dist[:, None] + carry) / v + wait[:, None]
        depot = total.argmin(axis=0)
        cols = np.arange(len(tasks))
        z = self.block_z[tasks]
        handling = cfg.task.pick_time + cfg.task.place_time + z * cfg.task.lift_time_per_layer
        eta = total[depot, cols] + handling + 2 * accel_penalty
        e = cfg.energy
        g, m, mb = e.gravity, cfg.robot.mass, self.structure.block_mass
        roll = e.rolling_coeff * g * (m * dist[depot] + (m + mb) * carry[depot, cols]) / e.drive_efficiency
        kinetic = (m + (m + mb)) * v * v / 2 / e.drive_efficiency
        lift = self.lift_energy[tasks]
        pose = lay.best_pose[depot, tasks]
        home = self._charger_energy(lay.pose_charger_dist[pose])
        need = roll + kinetic + lift + e.idle_power * eta + home + cfg.robot.battery_reserve * cfg.robot.battery_capacity
        return eta, depot, need

    def available_tasks(self) -> np.ndarray:
        return np.flatnonzero(self.block_state == BlockState.OPEN)

    def _compute_offers(self) -> None:
        """Fill the K candidate slots of every deciding robot (others get empty slots)."""
        k = self.k
        self.offers = np.full((self.n, k), -1, dtype=np.int64)
        self.offer_depot = np.full((self.n, k), -1, dtype=np.int64)
        self.offer_eta = np.zeros((self.n, k))
        self.offer_valid = np.zeros((self.n, k), dtype=bool)
        self.offer_contention = np.zeros((self.n, k))
        deciding = np.flatnonzero(self.needs_decision)
        avail = self.available_tasks()
        if not deciding.size or not avail.size:
            return
        mode = self.cfg.decision.offer
        n_prio = {"priority": k, "eta": 0, "mixed": (k + 1) // 2}[mode]
        place_xy = self.layout.block_xy[avail]
        up = ~DOWN[self.status]
        dist_all = np.linalg.norm(self.pos[:, None, :] - place_xy[None], axis=-1)
        critical = self.battery < self._critical_energy()
        for r in deciding:
            eta, depot, need = self.task_estimates(r, avail)
            chosen = list(range(min(n_prio, len(avail))))  # avail is sorted by priority already
            for j in np.argsort(eta, kind="stable"):
                if len(chosen) >= k:
                    break
                if j not in chosen:
                    chosen.append(int(j))
            sel = np.array(chosen, dtype=np.int64)
            m = len(sel)
            self.offers[r, :m] = avail[sel]
            self.offer_depot[r, :m] = depot[sel]
            self.offer_eta[r, :m] = eta[sel]
            self.offer_valid[r, :m] = (need[sel] <= self.battery[r]) & ~critical[r]
            closer = (dist_all[:, sel] < dist_all[r, sel][None]) & up[:, None]
            self.offer_contention[r, :m] = closer.sum(axis=0)

    # ------------------------------------------------------------------ step
    def _zero_events(self) -> dict[str, np.ndarray]:
        return {name: np.zeros(self.n) for name in EVENT_NAMES}

    def step(self, actions: np.ndarray) -> dict[str, np.ndarray]:
        """Apply one action per robot, advance to the next decision epoch, return event counters."""
        actions = np.asarray(actions, dtype=np.int64).reshape(self.n)
        self._step_events = self._zero_events()
        energy0 = self.energy.sum(axis=1)
        placed0 = self.n_placed
        t0 = self.time
        self._apply_actions(actions)
        if not self.needs_decision.any():
            self._advance()
        ev = self._step_events
        ev["elapsed"][:] = self.time - t0
        ev["energy"][:] = self.energy.sum(axis=1) - energy0
        ev["team_progress"][:] = (self.n_placed - placed0) / self.n_blocks
        self._compute_offers()
        return ev

    def _apply_actions(self, actions: np.ndarray) -> None:
        mask = self.action_mask()
        legal = mask[np.arange(self.n), np.clip(actions, 0, self.n_actions - 1)] & (actions >= 0) & (
            actions < self.n_actions
        )
        self.invalid_actions += int((~legal).sum())
        deciding = self.needs_decision
        fallback = np.where(deciding, np.where(mask[:, self.WAIT], self.WAIT, self.RECHARGE), self.CONTINUE)
        actions = np.where(legal, actions, fallback)
        claims: dict[int, list[int]] = {}
        for r in np.flatnonzero(deciding):
            a = int(actions[r])
            if a < self.k:
                claims.setdefault(int(self.offers[r, a]), []).append(int(r))
            elif a == self.WAIT:
                self.status[r] = Status.WAITING
                self.timer_end[r] = self.time + self.cfg.task.wait_time
            elif a == self.RECHARGE:
                self._start_recharge(int(r))
        slot_of = {int(r): int(actions[r]) for r in np.flatnonzero(deciding)}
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
        dist = np.array([lay.path_length(self.pos[r], c) for c in lay.chargers])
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

    # ------------------------------------------------------------------ advance
    def _advance(self) -> None:
        """Simulate until a robot needs a decision, ``physics.max_interval`` has passed (a soft end:
        a physics substep may overrun it), the structure is complete or the time limit is hit."""
        limit = self.time_limit
        t_end = min(self.time + self.cfg.physics.max_interval, limit)
        dt = self.cfg.physics.dt
        while self.time < t_end - _EPS and not self.terminated:
            moving = MOVING[self.status]
            if moving.any():
                h = min(dt, limit - self.time)
                # pymunk's overlap correction scales with 1/h: never step it for a sliver of time
                stepped = h >= _MIN_SUBSTEP * dt
                if stepped:
                    self._physics_substep(h, moving)
                else:
                    self._accrue(h)
                self.time += h
                if stepped:
                    self._check_arrivals(moving & MOVING[self.status])
            else:
                h = max(min(self._next_event_time(), t_end) - self.time, 0.0)
                self._accrue(h)
                self.time += h
            self._process_timers()
            if (self.status == Status.IDLE).any():
                break

    def _next_event_time(self) -> float:
        t = float(self.timer_end.min())
        if self._fault_i < len(self._fault_events):
            t = min(t, self._fault_events[self._fault_i][0])
        return min(t, self._next_broadcast)

    def _accrue(self, h: float, motion: np.ndarray | None = None) -> None:
        """Idle power, motion energy, charging and time bookkeeping over ``h`` seconds."""
        if h <= 0:
            return
        cfg = self.cfg
        status = self.status
        down = DOWN[status]
        idle = np.where(down, 0.0, cfg.energy.idle_power * h)
        self.energy[:, 1] += idle
        self.battery -= idle
        if motion is not None:
            self.energy[:, 0] += motion
            self.battery -= motion
        charging = status == Status.CHARGING
        if charging.any():
            self.battery += charging * (cfg.site.charge_power * h)
        self.work_time += WORKING[status] * h
        self.idle_time += IDLING[status] * h
        self.down_time += down * h
        if self.battery.min() <= 0.0 or charging.any():
            self._check_battery()

    def _check_battery(self) -> None:
        np.clip(self.battery, 0.0, self.cfg.robot.battery_capacity, out=self.battery)
        for r in np.flatnonzero((self.battery <= 0.0) & ~DOWN[self.status]):
            self._take_down(int(r), Status.DEAD)

    def _physics_substep(self, h: float, moving: np.ndarray) -> None:
        cfg = self.cfg
        v_max, a_max = cfg.robot.max_speed, cfg.robot.max_accel
        delta = self.waypoint - self.pos
        dist = np.sqrt((delta * delta).sum(axis=1))
        passed = moving & self.has_more & (dist < _WAYPOINT_RADIUS)
        if passed.any():
            for r in np.flatnonzero(passed):
                self.paths[r].pop(0)
                self._set_waypoint(int(r))
            delta = self.waypoint - self.pos
            dist = np.sqrt((delta * delta).sum(axis=1))
        direction = delta / np.maximum(dist, _EPS)[:, None]
        side = self.time < self.sidestep_until
        if side.any():
            ang = side * self.side_sign * _SIDESTEP_ANGLE
            c, sn = np.cos(ang), np.sin(ang)
            dx, dy = direction[:, 0].copy(), direction[:, 1]
            direction = np.stack([c * dx - sn * dy, sn * dx + c * dy], axis=1)
        speed = np.minimum(v_max, np.sqrt(2 * a_max * (dist + self.waypoint_rest))) * moving
        dv = direction * speed[:, None] - self.vel
        dv_norm = np.sqrt((dv * dv).sum(axis=1))
        cmd = (self.vel + dv * np.minimum(1.0, a_max * h / np.maximum(dv_norm, _EPS))[:, None]) * moving[:, None]
        prev2 = (self.vel * self.vel).sum(axis=1)
        self._native_vel[self._rows] = cmd[self._robots]
        self._vel_buf.set_float_buf(self._native_vel)
        pb.set_space_bodies(self.space, pb.BodyFields.VELOCITY, self._vel_buf)
        self.space.step(h)
        self.substeps += 1
        self._buf.clear()
        pb.get_space_bodies(self.space, self._flags, self._buf)
        native = np.frombuffer(self._buf.float_buf(), dtype=np.float64)[: 4 * self._native_count]
        native = native.reshape(self._native_count, 4)[self._rows]
        self.pos[self._robots] = native[:, 0:2]
        self.vel[self._robots] = native[:, 2:4]
        e = cfg.energy
        cmd2 = (cmd * cmd).sum(axis=1)
        rolling = e.rolling_coeff * e.gravity * h * np.sqrt(cmd2)
        kinetic = np.maximum(0.5 * (cmd2 - prev2), 0.0)
        self._accrue(h, motion=self.mass * (rolling + kinetic) * moving / e.drive_efficiency)
        actual2 = (self.vel * self.vel).sum(axis=1)
        stalled = moving & (actual2 < (_STALL_SPEED * np.maximum(speed, 0.25)) ** 2)
        self.stall_time = (self.stall_time + h) * stalled
        self.pose_stall = (self.pose_stall + h) * stalled
        self.errand_stall += h * stalled
        start_side = self.stall_time > _STALL_TIME
        if start_side.any():
            self.sidestep_until[start_side] = self.time + _SIDESTEP_TIME
            self.stall_time[start_side] = 0.0

    def _check_arrivals(self, moving: np.ndarray) -> None:
        """Robots that reached their goal start their next phase; robots stalled on one errand for
        ``_ERRAND_TIMEOUT`` s give it up (the task became impossible) and need a decision."""
        to_goal = self.goal - self.pos
        goal_dist = np.sqrt((to_goal * to_goal).sum(axis=1))
        arrived = moving & (goal_dist <= self.goal_radius)
        placing = moving & (self.status == Status.TO_SITE)
        arrived |= placing & (self.pose_stall >= _POSE_STALL_TIME) & (goal_dist <= _POSE_NEAR)
        if (arrived & placing).any():  # the arm must reach the block from where the robot stands
            gap = np.linalg.norm(self.layout.block_xy[np.maximum(self.task, 0)] - self.pos, axis=1)
            arrived &= ~placing | (gap <= self.cfg.robot.reach)
        for r in np.flatnonzero(arrived):
            self._arrive(int(r))
        for r in np.flatnonzero(moving & ~arrived & (self.errand_stall > _ERRAND_TIMEOUT)):
            self._give_up(int(r))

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
            self._check_battery()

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

    def _process_timers(self) -> None:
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
        self.layer_placed[self.block_z[t]] += 1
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
        self._refresh_order()

    def _unfreeze(self, r: int) -> None:
        self.space.remove(self.markers.pop(r))
        body = self.bodies[r]
        body.position = tuple(self.pos[r])
        body.velocity = (0.0, 0.0)
        self.space.add(body, *body.shapes)
        self._refresh_order()

    def _refresh_order(self) -> None:
        """Map pymunk's native body order (which the batch API reads and writes in, and which
        changes when bodies leave or rejoin the space) to robot indices."""
        buf = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, buf)
        ids = [int(i) for i in np.frombuffer(buf.int_buf(), dtype=np.uintp)]
        self._native_count = len(ids)  # includes the static body that holds walls and blocks
        self._rows = np.array([k for k, i in enumerate(ids) if i in self._robot_of_id], dtype=np.int64)
        self._robots = np.array([self._robot_of_id[i] for i in ids if i in self._robot_of_id], dtype=np.int64)
        self._native_vel = np.zeros((self._native_count, 2))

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
        alive_time = np.maximum(self.time - self.down_time, _EPS)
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
            "utilization": float((self.work_time / alive_time).mean()),
            "idle_fraction": float((self.idle_time / alive_time).mean()),
            "downtime_share": float((self.down_time / max(self.time, _EPS)).mean()),
            "time_limit": self.time_limit,
        }
