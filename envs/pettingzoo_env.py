"""``ConstructionEnv``: the construction site as a PettingZoo ``ParallelEnv``.

Every robot is an agent for the whole episode: a failed robot stays in ``agents`` with
``continue`` as its only legal action, because no fault ends the episode. All agents terminate
together when the structure is complete and truncate together at the time limit.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from .config import SiteConfig, load_scenario
from .core import EnvCore, Transition
from .keys import ACTION_MASK, OBSERVATION
from .render import render_site
from .rewards import DEFAULT_REWARD, reward_config, reward_terms, total_reward


class ConstructionEnv(ParallelEnv):
    """PettingZoo parallel env of one site. ``config`` is a scenario name, YAML path, mapping or
    :class:`SiteConfig`; ``reward`` a shipped reward name, a reward YAML or a terms mapping (the
    same terms the TorchRL reward transforms compute); ``overrides`` go to :func:`load_scenario`."""

    metadata = {"name": "arl_construction_v0", "render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        config: str | Path | Mapping[str, Any] | SiteConfig = "site10x100",
        render_mode: str | None = None,
        reward: str | Path | Mapping[str, Any] = DEFAULT_REWARD,
        **overrides: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r} not supported (allowed: None, 'rgb_array')")
        self.cfg = load_scenario(config, **overrides)
        self.core = EnvCore(self.cfg)
        self.reward_terms = reward_terms(reward_config(reward))
        self.render_mode = render_mode
        self.possible_agents = [f"robot_{i}" for i in range(self.cfg.n_robots)]
        self.agents: list[str] = []
        n_obs, n_act = self.core.obs.size, self.core.site.actions.n
        self._obs_space = spaces.Dict(
            {
                OBSERVATION: spaces.Box(-np.inf, np.inf, (n_obs,), np.float32),
                ACTION_MASK: spaces.Box(0, 1, (n_act,), np.int8),
            }
        )
        self._act_space = spaces.Discrete(n_act)
        self.state_space = spaces.Box(-np.inf, np.inf, (self.core.obs.state_size,), np.float32)
        self._last: Transition | None = None

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Space:
        return self._act_space

    @property
    def site(self):
        """The underlying :class:`~arl.envs.site.Site` (read-only use: baselines, rendering)."""
        return self.core.site

    def _split(self, tr: Transition) -> tuple[dict, dict]:
        obs = {
            a: {OBSERVATION: tr.observation[i], ACTION_MASK: tr.action_mask[i].astype(np.int8)}
            for i, a in enumerate(self.possible_agents)
        }
        site = self.core.site
        done = tr.terminated or tr.truncated
        metrics = site.episode_metrics() if done else None
        infos = {}
        for i, a in enumerate(self.possible_agents):
            info: dict[str, Any] = {name: float(v[i]) for name, v in tr.events.items()}
            info["candidates"] = site.state.offers[i].copy()
            if metrics is not None:
                info["episode"] = metrics
            infos[a] = info
        return obs, infos

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        self._last = self.core.reset(seed)
        self.agents = list(self.possible_agents)
        return self._split(self._last)

    def step(self, actions: Mapping[str, int]) -> tuple[dict, dict, dict, dict, dict]:
        if not self.agents:
            raise RuntimeError("step() called on a finished episode: call reset() first")
        default = self.core.site.actions.cont
        vector = np.array([int(actions.get(a, default)) for a in self.possible_agents])
        tr = self.core.step(vector)
        self._last = tr
        obs, infos = self._split(tr)
        reward = total_reward(self.reward_terms, tr.events)
        rewards = {a: float(reward[i]) for i, a in enumerate(self.possible_agents)}
        terms = {a: tr.terminated for a in self.possible_agents}
        truncs = {a: tr.truncated and not tr.terminated for a in self.possible_agents}
        if tr.terminated or tr.truncated:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def state(self) -> np.ndarray:
        if self._last is None:
            raise RuntimeError("state() called before reset()")
        return self._last.state

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            return None
        return render_site(self.core.site)

    def close(self) -> None:
        self._last = None
