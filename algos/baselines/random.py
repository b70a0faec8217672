"""``random``: a uniformly random legal action per robot (uses only the action mask)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import DecisionContext, Policy


@dataclass
class RandomConfig:
    pass


def random_legal(mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One uniformly random legal action per row of a boolean mask."""
    return np.where(mask, rng.random(mask.shape), -1.0).argmax(axis=-1)


class RandomPolicy(Policy):
    """The floor every allocation method must beat."""

    def __init__(self, cfg: RandomConfig | None = None) -> None:
        self.rng = np.random.default_rng(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, ctx: DecisionContext) -> np.ndarray:
        return random_legal(ctx.action_mask, self.rng)
