"""The dynamic state of B sites in shared arrays: each site's state is one row of (B, ...) arrays.

A :class:`~arl.envs.site.Site` holds views of its row, so its per-robot event logic (claims,
arrivals, timers, faults) reads and writes the shared arrays in place, while the physics between
decision epochs (:func:`arl.envs.physics.advance`), the action masks and the observations run as
one vectorized pass over all B sites. Site code must therefore write these arrays in place
(``a[...] = x``), never rebind them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .bodies import RobotWorlds
from .codes import ActionLayout
from .config import SiteConfig
from .layout import SiteLayout, build_layout
from .structure import Structure

if TYPE_CHECKING:
    from .site import Site

GLOBAL_HEAD = 5  # placed share, stability, remaining share, active share, elapsed share


def state_fields(cfg: SiteConfig, structure: Structure) -> dict[str, tuple[tuple[int, ...], type]]:
    """Per-site shape and dtype of every array of a site's dynamic state."""
    n, k = cfg.n_robots, cfg.decision.n_candidates
    n_columns = len({(x, y) for x, y, _ in structure.cells.tolist()})
    f, i, b = np.float64, np.int64, np.bool_
    robot = {name: ((n,), f) for name in (
        "timer_end", "battery", "mass", "goal_radius", "waypoint_rest", "stall_time", "pose_stall", "errand_stall",
        "sidestep_until", "side_sign", "snapshot_time",
    )}
    robot |= {name: ((n,), i) for name in ("status", "task", "depot", "charger", "pose")}
    robot |= {name: ((n, 2), f) for name in ("pos", "vel", "goal", "waypoint")}
    robot |= {
        "carry": ((n,), b),
        "has_more": ((n,), b),
        "energy": ((n, 3), f),  # motion, idle, lift (J)
        "phase_time": ((n, 3), f),  # seconds working (on a task), idling (waiting), down
        "snapshot": ((n, GLOBAL_HEAD + cfg.obs.n_layer_bins), f),  # last global broadcast heard
        "offers": ((n, k), i),
        "offer_depot": ((n, k), i),
        "offer_eta": ((n, k), f),
        "offer_valid": ((n, k), b),
        "offer_contention": ((n, k), f),
        "mask": ((n, ActionLayout(k).n), b),
    }
    site = {
        "block_state": ((structure.n_blocks,), i),
        "column_top": ((n_columns,), f),
        "depot_load": ((cfg.site.n_depots,), i),
        "charger_load": ((cfg.site.n_chargers,), i),
        "clock": ((), f),
        "time_limit": ((), f),
        "placed": ((), i),
        "next_broadcast": ((), f),
        "next_fault": ((), f),
    }
    return robot | site


class SiteStore:
    """Shared state arrays of ``n_sites`` sites of one scenario, plus its static geometry (layout,
    block layers and columns, lifting energies)."""

    def __init__(self, cfg: SiteConfig, structure: Structure, n_sites: int) -> None:
        self.cfg = cfg
        self.structure = structure
        self.layout: SiteLayout = build_layout(cfg, structure)
        self.actions = ActionLayout(cfg.decision.n_candidates)
        self.block_z = structure.cells[:, 2].copy()
        columns: dict[tuple[int, int], int] = {}
        self.block_column = np.array([columns.setdefault((x, y), len(columns)) for x, y, _ in structure.cells.tolist()])
        self.column_xy = np.zeros((len(columns), 2))
        self.column_xy[self.block_column] = self.layout.block_xy
        # lifting a block raises its centre of mass from the ground to its place: m g (z + 1/2) b
        centre = self.layout.block_height - structure.block_size / 2
        self.lift_energy = structure.block_mass * cfg.energy.gravity * centre / cfg.energy.lift_efficiency
        self.n_sites = n_sites
        self.fields = state_fields(cfg, structure)
        for name, (shape, dtype) in self.fields.items():
            setattr(self, name, np.zeros((n_sites, *shape), dtype=dtype))
        self.sites: list[Site | None] = [None] * n_sites
        self.worlds = RobotWorlds(n_sites, cfg.n_robots)

    def row(self, b: int) -> dict[str, np.ndarray]:
        """Views of site ``b``'s row of every array with a per-robot or per-site array shape."""
        return {name: getattr(self, name)[b] for name, (shape, _) in self.fields.items() if shape}
