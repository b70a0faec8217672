"""Material deliveries: how many blocks each depot holds at the start and when more arrive.

Every block is counted against one depot, the one that stocks it with the shortest carry (ties by
depot order), so a depot's deliveries add up to its share of the structure and the whole
structure is delivered exactly once. A depot starts with ``initial`` of its share (rounded down)
and receives the rest in batches of ``batch`` blocks; the gaps between its deliveries are drawn
uniformly in [0.5, 1.5] x ``interval`` from the config's seed. The schedule belongs to the
scenario (every episode sees the same one), so the completion lower bound can account for it.
A stocked block can be fetched at any depot that stocks it while that depot has blocks left. A
block dropped by a robot that goes down is brought back to its depot's stock (its task reopens).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import DeliveryConfig

UNLIMITED = np.iinfo(np.int32).max  # a depot's stock without deliveries: never runs out


@dataclass(frozen=True)
class DeliverySchedule:
    """Initial stock per depot and every delivery, in time order."""

    home: np.ndarray  # (n_blocks,) the depot each block is counted against (a dropped block goes back there)
    initial: np.ndarray  # (n_depots,) blocks in stock at the start (UNLIMITED without deliveries)
    times: np.ndarray  # (M,) arrival times (s), ascending
    depots: np.ndarray  # (M,) depot of each delivery
    counts: np.ndarray  # (M,) blocks it brings

    @property
    def last(self) -> float:
        """Arrival time of the last delivery (0 if there is none)."""
        return float(self.times[-1]) if len(self.times) else 0.0


def draw_schedule(cfg: DeliveryConfig, carry_dist: np.ndarray) -> DeliverySchedule:
    """The schedule of a site whose depots stock blocks with the carry lengths ``carry_dist``
    ((n_depots, n_blocks), inf where a depot does not stock a block)."""
    n_dep = carry_dist.shape[0]
    home = carry_dist.argmin(axis=0)
    none = np.zeros(0)
    if cfg.initial >= 1.0:
        return DeliverySchedule(home, np.full(n_dep, UNLIMITED, dtype=np.int64), none, none.astype(np.int64),
                                none.astype(np.int64))
    share = np.bincount(home, minlength=n_dep)
    initial = np.floor(cfg.initial * share).astype(np.int64)
    rng = np.random.default_rng(cfg.seed)
    times, depots, counts = [], [], []
    for d in range(n_dep):
        left, t = int(share[d] - initial[d]), 0.0
        while left > 0:
            t += cfg.interval * rng.uniform(0.5, 1.5)
            times.append(t)
            depots.append(d)
            counts.append(min(cfg.batch, left))
            left -= cfg.batch
    order = np.argsort(times, kind="stable")
    return DeliverySchedule(home, initial, np.asarray(times, dtype=float)[order],
                            np.asarray(depots, dtype=np.int64)[order], np.asarray(counts, dtype=np.int64)[order])
