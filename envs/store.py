"""The state of B sites of one scenario in shared arrays: each site's state is one row of them.

A :class:`SiteStore` is a :class:`~arl.envs.state.SiteState` whose fields carry a leading site
axis: ``store.battery`` is ``(B, n_robots)``. A :class:`~arl.envs.site.Site` holds the views of
its row (``store.row(b)``), so its per-robot event logic (claims, arrivals, timers, faults) reads
and writes the shared arrays in place, while the physics between decision epochs
(:func:`arl.envs.physics.advance`), the offers, the action masks and the observations run as one
vectorized pass over all B sites. The store holds arrays, the scenario's static part and the
sites' pymunk worlds (:class:`~arl.envs.bodies.RobotWorlds`, stepped in one compiled loop); it
knows nothing of the Site objects.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .bodies import RobotWorlds
from .codes import DOWN
from .config import SiteConfig
from .jit import njit
from .scenario import Scenario
from .state import GLOBAL_HEAD, STATE_FIELDS, SiteState
from .structure import Structure

__all__ = ["GLOBAL_HEAD", "SiteStore", "global_vectors"]


@dataclass(frozen=True, init=False, eq=False, repr=False)
class SiteStore(SiteState):
    """Every state field as one ``(n_sites, *shape)`` array, plus the scenario they belong to and
    the pymunk worlds of the sites, which :func:`~arl.envs.physics.advance` steps together."""

    scenario: Scenario
    n_sites: int
    worlds: RobotWorlds

    def __init__(self, cfg: SiteConfig, structure: Structure, n_sites: int) -> None:
        scenario = Scenario(cfg, structure)
        object.__setattr__(self, "scenario", scenario)
        object.__setattr__(self, "n_sites", n_sites)
        for f in STATE_FIELDS:
            shape = (n_sites, *scenario.dims.shape(f.spec.axes))
            object.__setattr__(self, f.name, np.full(shape, f.spec.fill, dtype=f.dtype))
        for f in STATE_FIELDS:
            if not f.spec.reset:
                getattr(self, f.name)[...] = scenario.parameters[f.name]
        object.__setattr__(self, "worlds", RobotWorlds(n_sites, cfg.n_robots))

    def row(self, b: int) -> SiteState:
        """Views of site ``b``'s row of every array (0-d views for per-site scalars)."""
        return SiteState(**{f.name: getattr(self, f.name)[b, ...] for f in STATE_FIELDS})

    def clear(self, b: int) -> None:
        """Set every per-episode field of site ``b`` to its start value; parameters stay."""
        for f in STATE_FIELDS:
            if f.spec.reset:
                getattr(self, f.name)[b, ...] = f.spec.fill


@njit
def _global_vectors(rows, placed, n_blocks, stab_num, stab_den, status, clock, time_limit, bin_placed, bin_total, out):
    n_robots = status.shape[1]
    for i in range(len(rows)):
        b = rows[i]
        share = placed[b] / n_blocks
        out[i, 0] = share
        out[i, 1] = stab_num[b] / stab_den[b] if stab_den[b] != 0 else 1.0
        out[i, 2] = 1.0 - share
        up = 0
        for r in range(n_robots):
            up += not DOWN[status[b, r]]
        out[i, 3] = up / n_robots
        out[i, 4] = clock[b] / time_limit[b]
        for j in range(len(bin_total)):
            out[i, GLOBAL_HEAD + j] = bin_placed[b, j] / bin_total[j] if bin_total[j] > 0 else 0.0


def global_vectors(store: SiteStore, rows: Sequence[int] | np.ndarray) -> np.ndarray:
    """(len(rows), GLOBAL_HEAD + bins) true global progress of the sites at ``rows``: placed
    share, stability, remaining share, share of robots up, elapsed share of the time limit, then
    the placed share of each layer bin."""
    rows = np.asarray(rows, dtype=np.int64)
    sc = store.scenario
    out = np.empty((len(rows), sc.dims.broadcast))
    _global_vectors(rows, store.placed, sc.n_blocks, store.stab_num, store.stab_den, store.status, store.clock,
                    store.time_limit, store.bin_placed, sc.bin_total, out)
    return out
