"""The legal actions of every robot: the one place that computes the action mask.

A deciding (idle) robot may accept a valid candidate slot, wait unless its battery is critical,
or recharge unless its battery is nearly full (and wait when nothing else is legal); a busy or
down robot may only continue. Masks are stored in ``store.mask``, which is what the agents are
given and what a step checks actions against.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .codes import Status
from .offers import critical_energy
from .store import SiteStore

FULL_BATTERY = 0.98  # above this share of capacity, recharging is not a legal action


def refresh_masks(store: SiteStore, rows: Sequence[int] | np.ndarray) -> None:
    """Recompute ``store.mask`` of the sites at ``rows`` from their current state. Resets and
    steps call it; a caller that changes robot state directly (a test, a scripted scenario) calls
    it before the next step."""
    rows = np.asarray(rows, dtype=np.int64)
    act = store.scenario.actions
    deciding = store.status[rows] == Status.IDLE
    battery = store.battery[rows]
    critical = battery < critical_energy(store, rows)
    mask = np.zeros((*deciding.shape, act.n), dtype=bool)
    mask[..., : act.k] = store.offer_valid[rows] & deciding[..., None]
    mask[..., act.wait] = deciding & ~critical
    mask[..., act.recharge] = deciding & (battery < FULL_BATTERY * store.battery_capacity[rows])
    mask[..., act.cont] = ~deciding
    mask[..., act.wait] |= deciding & ~mask.any(axis=-1)
    store.mask[rows] = mask
