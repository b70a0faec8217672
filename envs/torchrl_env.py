"""``ConstructionTorchEnv``: a native TorchRL multi-agent ``EnvBase`` over B independent sites.

Written natively rather than through ``PettingZooWrapper`` for two reasons: a failed robot must
not end the episode (the wrapper's ``done_on_any`` semantics), and ``batch_size=(B,)`` steps B
sites in one process so that one policy call serves B x N robots. Per-agent data lives under the
group ``"agents"`` with batch shape ``(*batch_size, n_robots)``; done, terminated and truncated are
given per agent and at the root. Each sub-env's episode seed is derived from the env seed, the
sub-env index and its episode count, so runs are reproducible for any B.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Binary, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from .config import SiteConfig, load_scenario
from .core import EnvCore, Transition
from .keys import (
    ACTION,
    ACTION_MASK,
    DONE,
    EVENTS,
    GROUP,
    OBSERVATION,
    REWARD,
    STATE,
    TERMINATED,
    TRUNCATED,
)
from .site import EVENT_NAMES
from .structure import load_structure


def episode_seed(base: int, env_index: int, episode: int) -> int:
    """Deterministic 32-bit episode seed of sub-env ``env_index``'s ``episode``-th episode."""
    return int(np.random.SeedSequence([base, env_index, episode]).generate_state(1)[0])


class ConstructionTorchEnv(EnvBase):
    """B construction sites as one batched TorchRL multi-agent env (``batch_size=()`` or ``(B,)``)."""

    def __init__(self, cfg: SiteConfig, batch_size: Sequence[int] | torch.Size = (), device: Any = "cpu") -> None:
        batch_size = torch.Size(batch_size)
        if len(batch_size) > 1:
            raise ValueError(f"batch_size: at most one dimension (B,), got {tuple(batch_size)}")
        super().__init__(device=device, batch_size=batch_size)
        self.cfg = cfg
        structure = load_structure(cfg.structure)
        n_sites = batch_size[0] if batch_size else 1
        self.cores = [EnvCore(cfg, structure) for _ in range(n_sites)]
        self.n_agents = cfg.n_robots
        self._episodes = np.zeros(n_sites, dtype=np.int64)
        self._base_seed = 0
        self._last: list[Transition | None] = [None] * n_sites
        self._make_specs()

    # ------------------------------------------------------------------ specs
    def _make_specs(self) -> None:
        bs = self.batch_size
        n = self.n_agents
        core = self.cores[0]
        n_act = core.site.n_actions
        agent_shape = (*bs, n)
        events = Composite({name: Unbounded((*agent_shape, 1)) for name in EVENT_NAMES}, shape=agent_shape)
        self.observation_spec = Composite(
            {
                GROUP: Composite(
                    {
                        OBSERVATION: Unbounded((*agent_shape, core.obs.size)),
                        ACTION_MASK: Binary(n=n_act, shape=(*agent_shape, n_act), dtype=torch.bool),
                        EVENTS: events,
                    },
                    shape=agent_shape,
                ),
                STATE: Unbounded((*bs, core.obs.state_size)),
            },
            shape=bs,
        )
        self.action_spec = Composite(
            {GROUP: Composite({ACTION: Categorical(n_act, shape=agent_shape)}, shape=agent_shape)}, shape=bs
        )
        self.reward_spec = Composite(
            {GROUP: Composite({REWARD: Unbounded((*agent_shape, 1))}, shape=agent_shape)}, shape=bs
        )
        flag = lambda shape: Binary(n=1, shape=(*shape, 1), dtype=torch.bool)  # noqa: E731
        self.done_spec = Composite(
            {
                DONE: flag(bs),
                TERMINATED: flag(bs),
                TRUNCATED: flag(bs),
                GROUP: Composite(
                    {DONE: flag(agent_shape), TERMINATED: flag(agent_shape), TRUNCATED: flag(agent_shape)},
                    shape=agent_shape,
                ),
            },
            shape=bs,
        )

    # ------------------------------------------------------------------ helpers
    def _pack(self, transitions: list[Transition], with_reward: bool) -> TensorDict:
        n = self.n_agents
        stack = lambda xs: np.stack(xs) if self.batch_size else xs[0]  # noqa: E731
        obs = torch.from_numpy(stack([t.observation for t in transitions]))
        mask = torch.from_numpy(stack([t.action_mask for t in transitions]))
        state = torch.from_numpy(stack([t.state for t in transitions]))
        events = {
            name: torch.from_numpy(stack([t.events[name] for t in transitions])).unsqueeze(-1) for name in EVENT_NAMES
        }
        term = torch.from_numpy(stack([np.array([t.terminated]) for t in transitions]))
        trunc = torch.from_numpy(stack([np.array([t.truncated and not t.terminated]) for t in transitions]))
        done = term | trunc
        bs = self.batch_size
        agent_shape = (*bs, n)

        def per_agent(x: torch.Tensor) -> torch.Tensor:
            return x.unsqueeze(-2).expand(*agent_shape, 1).clone()

        group: dict[str, Any] = {
            OBSERVATION: obs,
            ACTION_MASK: mask,
            EVENTS: TensorDict(events, batch_size=agent_shape),
            DONE: per_agent(done),
            TERMINATED: per_agent(term),
            TRUNCATED: per_agent(trunc),
        }
        if with_reward:
            group[REWARD] = torch.from_numpy(stack([t.reward for t in transitions])).unsqueeze(-1)
        return TensorDict(
            {
                GROUP: TensorDict(group, batch_size=agent_shape),
                STATE: state,
                DONE: done,
                TERMINATED: term,
                TRUNCATED: trunc,
            },
            batch_size=bs,
            device=self.device,
        )

    def _reset_which(self, tensordict: TensorDictBase | None) -> np.ndarray:
        n_sites = len(self.cores)
        if tensordict is None:
            return np.ones(n_sites, dtype=bool)
        flags = tensordict.get("_reset", None)
        if flags is None:
            flags = tensordict.get((GROUP, "_reset"), None)
            if flags is not None:
                flags = flags.any(-2)
        if flags is None:
            return np.ones(n_sites, dtype=bool)
        return flags.reshape(n_sites).cpu().numpy().astype(bool)

    # ------------------------------------------------------------------ EnvBase API
    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        which = self._reset_which(tensordict)
        for i, core in enumerate(self.cores):
            if which[i] or self._last[i] is None:
                self._last[i] = core.reset(episode_seed(self._base_seed, i, int(self._episodes[i])))
                self._episodes[i] += 1
        return self._pack(self._last, with_reward=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict.get((GROUP, ACTION)).reshape(len(self.cores), self.n_agents).cpu().numpy()
        self._last = [
            self._idle(last) if last.terminated or last.truncated else core.step(actions[i])
            for i, (core, last) in enumerate(zip(self.cores, self._last))
        ]
        return self._pack(self._last, with_reward=True)

    @staticmethod
    def _idle(last: Transition) -> Transition:
        """A finished sub-env stepped before its reset stays as it is, with zero reward and events."""
        return replace(last, reward=np.zeros_like(last.reward), events={k: np.zeros_like(v) for k, v in last.events.items()})

    def _set_seed(self, seed: int | None) -> None:
        self._base_seed = 0 if seed is None else int(seed)
        self._episodes[:] = 0
        self._last = [None] * len(self.cores)

    @property
    def sites(self) -> list:
        """The underlying :class:`~arl.envs.site.Site` objects, one per batch entry."""
        return [core.site for core in self.cores]


def make_env(
    name_or_config: str | Path | Mapping[str, Any] | SiteConfig = "site10x100",
    batch_size: Sequence[int] | torch.Size = (),
    device: Any = "cpu",
    **overrides: Any,
) -> ConstructionTorchEnv:
    """The TorchRL multi-agent env of a scenario (name, YAML path, mapping or config).

    ``overrides`` are scenario fields, nested sections as mappings, e.g.
    ``make_env("site_small", batch_size=(4,), faults={"downtime_fraction": 0.2})``.
    """
    return ConstructionTorchEnv(load_scenario(name_or_config, **overrides), batch_size=batch_size, device=device)
