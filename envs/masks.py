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
from .jit import njit
from .offers import critical_energy, offer_params
from .store import SiteStore

FULL_BATTERY = 0.98  # above this share of capacity, recharging is not a legal action
_IDLE = int(Status.IDLE)


@njit
def _masks(rows, k, wait, recharge, cont, params, chargers, status, pos, battery, capacity, empty_mass,
           drive_efficiency, max_speed, offer_valid, mask):
    for b in rows:
        for r in range(status.shape[1]):
            mask[b, r] = False
            if status[b, r] != _IDLE:
                mask[b, r, cont] = True
                continue
            critical = battery[b, r] < critical_energy(params, b, r, pos, chargers, capacity, empty_mass,
                                                       drive_efficiency, max_speed)
            offered = False
            for j in range(k):
                mask[b, r, j] = offer_valid[b, r, j]
                offered |= offer_valid[b, r, j]
            recharging = battery[b, r] < FULL_BATTERY * capacity[b, r]
            mask[b, r, recharge] = recharging
            mask[b, r, wait] = not critical or not (offered or recharging)  # waiting is the fallback


def refresh_masks(store: SiteStore, rows: Sequence[int] | np.ndarray) -> None:
    """Recompute ``store.mask`` of the sites at ``rows`` from their current state. Resets and
    steps call it; a caller that changes robot state directly (a test, a scripted scenario) calls
    it before the next step."""
    act = store.scenario.actions
    _masks(np.asarray(rows, dtype=np.int64), act.k, act.wait, act.recharge, act.cont, offer_params(store),
           store.scenario.layout.chargers, store.status, store.pos, store.battery, store.battery_capacity,
           store.empty_mass, store.drive_efficiency, store.max_speed, store.offer_valid, store.mask)
