"""The uniformly random legal policy: the floor every allocation method must beat."""

from __future__ import annotations

import numpy as np


class RandomPolicy:
    """Picks one legal action per robot uniformly at random (uses only the action mask)."""

    def __init__(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def __call__(self, action_mask: np.ndarray) -> np.ndarray:
        """(n_robots, n_actions) bool mask -> (n_robots,) int actions."""
        scores = self.rng.random(action_mask.shape)
        return np.where(action_mask, scores, -1.0).argmax(axis=-1)
