"""One site plus its observation builder and reward: the engine behind both env APIs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import SiteConfig
from .observation import ObservationBuilder
from .rewards import hierarchical_reward
from .site import EVENT_NAMES, Site
from .structure import Structure


@dataclass
class Transition:
    """What one reset or step returns, as numpy arrays over robots."""

    observation: np.ndarray  # (n, obs_size) float32
    action_mask: np.ndarray  # (n, n_actions) bool
    state: np.ndarray  # (state_size,) float32
    events: dict[str, np.ndarray]  # name -> (n,) float32
    reward: np.ndarray  # (n,) float32
    terminated: bool
    truncated: bool


class EnvCore:
    """Runs a :class:`Site` and turns its state into observations, masks and rewards."""

    def __init__(self, cfg: SiteConfig, structure: Structure | None = None) -> None:
        self.cfg = cfg
        self.site = Site(cfg, structure)
        self.obs = ObservationBuilder(self.site)

    def _transition(self, events: dict[str, np.ndarray]) -> Transition:
        s = self.site
        return Transition(
            observation=self.obs.observe(),
            action_mask=s.action_mask(),
            state=self.obs.state(),
            events={k: v.astype(np.float32) for k, v in events.items()},
            reward=np.asarray(hierarchical_reward(events, self.cfg.reward), dtype=np.float32),
            terminated=s.terminated,
            truncated=s.truncated,
        )

    def reset(self, seed: int | None = None) -> Transition:
        self.site.reset(seed)
        return self._transition({k: np.zeros(self.site.n) for k in EVENT_NAMES})

    def step(self, actions: np.ndarray) -> Transition:
        return self._transition(self.site.step(actions))
