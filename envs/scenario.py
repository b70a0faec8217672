"""The static part of a scenario, computed once and shared by every site of a store.

Geometry and tables that depend only on the config and the structure, never on the episode:
the layout (depots, chargers, poses, path tables), block layers, columns, supports and lateral
neighbours, layer bins, lifting heights, the state's array sizes, the default robot and block
parameters, and the episode time limit derived from them.
"""

from __future__ import annotations

import numpy as np

from .codes import ActionLayout
from .config import ConfigError, SiteConfig
from .deliveries import DeliverySchedule, draw_schedule
from .layout import SiteLayout, block_types, build_layout
from .state import GLOBAL_HEAD, Dims
from .structure import Structure


class Scenario:
    """One scenario's static geometry and default parameters."""

    def __init__(self, cfg: SiteConfig, structure: Structure) -> None:
        self.cfg = cfg
        self.structure = structure
        self.layout: SiteLayout = build_layout(cfg, structure)
        self.actions = ActionLayout(cfg.decision.n_candidates)
        self.n_robots = cfg.n_robots
        self.n_blocks = structure.n_blocks
        cells = structure.cells.tolist()
        self.block_z: np.ndarray = structure.cells[:, 2].copy()  # (n_blocks,) layer of each block
        columns: dict[tuple[int, int], int] = {}
        self.block_column = np.array([columns.setdefault((x, y), len(columns)) for x, y, _ in cells])  # (n_blocks,)
        self.column_xy = np.zeros((len(columns), 2))  # (n_columns, 2) column centres (m)
        self.column_xy[self.block_column] = self.layout.block_xy
        self.above = np.full(self.n_blocks, -1, dtype=np.int64)  # (n_blocks,) block resting on it; -1 none
        has_support = structure.support >= 0
        self.above[structure.support[has_support]] = np.flatnonzero(has_support)
        index = {tuple(c): i for i, c in enumerate(cells)}
        self.neighbours: list[list[int]] = [  # lateral neighbours of each block in the target
            [index[n] for n in ((x + 1, y, z), (x - 1, y, z), (x, y + 1, z), (x, y - 1, z)) if n in index]
            for x, y, z in cells
        ]
        bins = cfg.obs.n_layer_bins
        self.layer_bin = np.minimum(self.block_z, bins - 1)  # (n_blocks,) layers beyond the bins merge into the last
        self.bin_total = np.bincount(self.layer_bin, minlength=bins).astype(float)  # (bins,) blocks per bin
        # lifting a block raises its centre of mass from the ground to its place: (z + 1/2) b
        self.lift_height = self.layout.block_height - structure.block_size / 2  # (n_blocks,) (m)
        self.dims = Dims(
            robots=cfg.n_robots, slots=self.actions.k, actions=self.actions.n, blocks=self.n_blocks,
            columns=len(columns), depots=cfg.site.n_depots, chargers=cfg.site.n_chargers,
            poses=len(self.layout.poses), bins=bins, broadcast=GLOBAL_HEAD + bins,
        )
        self.deliveries: DeliverySchedule = draw_schedule(cfg.deliveries, self.layout.carry_dist)
        self.parameters = self._default_parameters()
        limit = cfg.episode.time_limit or cfg.episode.time_limit_factor * self.completion_lower_bound()
        self.parameters["time_limit"] = np.array(float(limit))

    @property
    def heavy_carriers(self) -> np.ndarray:
        """(n_robots,) bool: which robots are the fleet's heavy carriers (the last ``fleet.n_heavy``)."""
        return np.arange(self.n_robots) >= self.n_robots - self.cfg.fleet.n_heavy

    def _default_parameters(self) -> dict[str, np.ndarray]:
        """Value of every parameter field of the state (``reset=False``) but the time limit: the
        config's robot, fleet, energy, block-type and structure numbers for every robot and block.
        Raises :class:`ConfigError` for a fleet or block type that cannot be built."""
        cfg, n, nb = self.cfg, self.n_robots, self.n_blocks
        robot, fleet, energy = cfg.robot, cfg.fleet, cfg.energy
        if fleet.n_heavy > n:
            raise ConfigError(f"env.fleet.n_heavy: must be <= env.n_robots ({n}), got {fleet.n_heavy}")
        heavy = self.heavy_carriers
        pick = lambda standard, special: np.where(heavy, special, standard).astype(float)  # noqa: E731
        payload = pick(self.structure.block_mass, fleet.heavy_payload)
        block_type = block_types(cfg, self.structure).astype(np.int64)
        block_mass = np.full(nb, self.structure.block_mass)
        if cfg.blocks.heavy_mass > 0:
            if cfg.blocks.n_types < 2:
                raise ConfigError(f"env.blocks.heavy_mass: needs env.blocks.n_types >= 2 (the last type is the heavy one), "
                                  f"got n_types {cfg.blocks.n_types}")
            block_mass[block_type == cfg.blocks.n_types - 1] = cfg.blocks.heavy_mass
        if block_mass.max() > payload.max():
            raise ConfigError(f"env.blocks.heavy_mass: {block_mass.max()} kg blocks exceed every robot's payload "
                              f"(at most {payload.max()} kg: set env.fleet.n_heavy and heavy_payload)")
        return {
            "max_speed": pick(robot.max_speed, fleet.heavy_speed),
            "max_accel": pick(robot.max_accel, fleet.heavy_accel),
            "battery_capacity": pick(robot.battery_capacity, fleet.heavy_battery),
            "payload_limit": payload,
            "drive_efficiency": np.full(n, energy.drive_efficiency),
            "empty_mass": pick(robot.mass, fleet.heavy_mass),
            "block_type": block_type,
            "block_mass": block_mass,
            "lift_energy": block_mass * energy.gravity * self.lift_height / energy.lift_efficiency,
        }

    def completion_lower_bound(self) -> float:
        """A simple lower bound on completion time (s), used to fix the episode time limit.

        The largest of: (1) total per-block work -- shortest carry from a depot that stocks the
        block, at the fastest robot's speed, picking, placing and lifting -- shared perfectly among
        all robots, and for every block mass the work of the blocks at least that heavy shared
        among the robots that can carry them, at the fastest one's speed (a heavy class of blocks
        waits for its few carriers); (2) depot throughput: all picks spread evenly over the depots,
        or the picks only one depot stocks, whichever is larger, served on all of a depot's slots in
        parallel; (3) the tallest column, built in sequence; (4) with deliveries, the last delivery
        and the quickest pick, carry and placing of one block after it (every delivered block is
        needed).
        """
        cfg, lay, par = self.cfg, self.layout, self.parameters
        handling = cfg.task.pick_time + cfg.task.place_time + self.block_z * cfg.task.lift_time_per_layer
        carry = lay.carry_dist.min(axis=0)
        per_block = carry / par["max_speed"].max() + handling
        work = per_block.sum() / self.n_robots
        for mass in np.unique(par["block_mass"])[1:]:  # the lightest mass is the all-robot case above
            able, heavy = par["payload_limit"] >= mass, par["block_mass"] >= mass
            share = (carry[heavy] / par["max_speed"][able].max() + handling[heavy]).sum() / able.sum()
            work = max(work, share)
        only_here = lay.supply & (lay.supply.sum(axis=0) == 1)[None, :]
        picks = max(self.n_blocks / cfg.site.n_depots, float(only_here.sum(axis=1).max()))
        depot = picks * cfg.task.pick_time / cfg.site.depot_capacity
        chain = np.bincount(self.block_column, weights=per_block).max()
        last = self.deliveries.last + per_block.min() if len(self.deliveries.times) else 0.0
        return float(max(work, depot, chain, last))
