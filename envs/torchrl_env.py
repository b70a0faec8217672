"""``ConstructionTorchEnv``: a native TorchRL multi-agent ``EnvBase`` over B independent sites.

Written natively rather than through ``PettingZooWrapper`` for two reasons: a failed robot must
not end the episode (the wrapper's ``done_on_any`` semantics), and ``batch_size=(B,)`` steps B
sites in one process so that one policy call serves B x N robots. Per-agent data lives under the
group ``"agents"`` with batch shape ``(*batch_size, n_robots)``; done, terminated and truncated are
given per agent and at the root. Each sub-env's episode seed is derived from the env seed, the
sub-env index and its episode count, so runs are reproducible for any B.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Binary, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from .config import SiteConfig, load_scenario
from .rewards import DEFAULT_REWARD, reward_config
from .core import BatchCore, MixtureCore, Transition
from .keys import (
    ACTION,
    ACTION_MASK,
    DONE,
    EVENTS,
    GROUP,
    OBSERVATION,
    PRESENT,
    REWARD,
    STATE,
    TERMINATED,
    TRUNCATED,
)
from .codes import EVENT_NAMES
from .scenarios import ScenarioDistribution
from .structure import load_structure


def episode_seed(base: int, env_index: int, episode: int) -> int:
    """Deterministic 32-bit episode seed of sub-env ``env_index``'s ``episode``-th episode."""
    return int(np.random.SeedSequence([base, env_index, episode]).generate_state(1)[0])


class ConstructionTorchEnv(EnvBase):
    """B construction sites as one batched TorchRL multi-agent env (``batch_size=()`` or ``(B,)``)."""

    def __init__(self, cfg: SiteConfig, batch_size: Sequence[int] | torch.Size = (), device: Any = "cpu",
                 scenarios: ScenarioDistribution | None = None) -> None:
        """B sites of scenario ``cfg``; with ``scenarios``, each sub-env draws a new scenario from
        that distribution at every reset (:class:`~arl.envs.core.MixtureCore`), ``cfg`` giving the
        team size, candidate slots and observation settings."""
        batch_size = torch.Size(batch_size)
        if len(batch_size) > 1:
            raise ValueError(f"batch_size: at most one dimension (B,), got {tuple(batch_size)}")
        super().__init__(device=device, batch_size=batch_size)
        self.cfg = cfg
        n_sites = batch_size[0] if batch_size else 1
        self.core: BatchCore | MixtureCore = (BatchCore(cfg, load_structure(cfg.structure), n_sites) if scenarios is None
                                              else MixtureCore(cfg, scenarios, n_sites))
        self.n_agents = self.core.n_robots  # a scenario distribution's largest team
        self._episodes = np.zeros(n_sites, dtype=np.int64)
        self._base_seed = 0
        self._last: Transition | None = None
        self._agent_shape = torch.Size((*batch_size, self.n_agents))
        self._make_specs()

    @property
    def padded(self) -> bool:
        """Whether some agent slots may hold no robot (a distribution of several team sizes); the
        env then reports ``("agents", "present")``."""
        return self.core.padded

    # ------------------------------------------------------------------ specs
    def _make_specs(self) -> None:
        bs = self.batch_size
        n = self.n_agents
        core = self.core
        n_act = core.n_actions
        agent_shape = (*bs, n)
        events = Composite({name: Unbounded((*agent_shape, 1)) for name in EVENT_NAMES}, shape=agent_shape)
        self.observation_spec = Composite(
            {
                GROUP: Composite(
                    {
                        OBSERVATION: Unbounded((*agent_shape, core.obs_size)),
                        ACTION_MASK: Binary(n=n_act, shape=(*agent_shape, n_act), dtype=torch.bool),
                        EVENTS: events,
                        **({PRESENT: Binary(n=1, shape=(*agent_shape, 1), dtype=torch.bool)} if self.padded else {}),
                    },
                    shape=agent_shape,
                ),
                STATE: Unbounded((*bs, core.state_size)),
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
    def _pack(self, tr: Transition, with_reward: bool) -> TensorDict:
        """The env's output TensorDict over the arrays of ``tr`` (shared, not copied: every
        transition :meth:`_merge` returns is fresh memory). Built with ``TensorDict._new_unsafe``,
        which skips the per-leaf shape and device checks of the public constructor (a third of a
        step's TorchRL overhead): every shape here is right by construction, and
        ``check_env_specs`` in the tests checks them against the specs."""
        bs = self.batch_size
        one = (lambda x: x) if bs else (lambda x: x[0])  # noqa: E731  # an unbatched env has no site axis
        each = (lambda x: x) if bs else (lambda x: x[:, 0])  # noqa: E731  # the same for (k, R, ...) stacks
        agent_shape = self._agent_shape
        term = tr.terminated[:, None]
        trunc = (tr.truncated & ~tr.terminated)[:, None]
        flags = np.stack([term | trunc, term, trunc])  # (3, R, 1): done, terminated, truncated
        # few torch calls, each costs microseconds here (caches are cold after a simulation step):
        # stacks built in numpy, one tensor each, unbound into views
        done, terminated, truncated = torch.from_numpy(each(flags)).unbind(0)
        agent_flags = torch.from_numpy(each(np.repeat(flags[:, :, None], self.n_agents, axis=2))).unbind(0)
        events = torch.from_numpy(each(np.stack([tr.events[name] for name in EVENT_NAMES])[..., None])).unbind(0)
        group: dict[str, Any] = {
            OBSERVATION: torch.from_numpy(one(tr.observation)),
            ACTION_MASK: torch.from_numpy(one(tr.action_mask)),
            EVENTS: TensorDict._new_unsafe(dict(zip(EVENT_NAMES, events)), batch_size=agent_shape, device=self.device),
            DONE: agent_flags[0],
            TERMINATED: agent_flags[1],
            TRUNCATED: agent_flags[2],
        }
        if tr.present is not None:
            group[PRESENT] = torch.from_numpy(one(tr.present)[..., None])
        if with_reward:  # the env's own reward is zero: reward transforms add the terms (arl.transforms)
            group[REWARD] = torch.zeros((*agent_shape, 1))
        root = {
            GROUP: TensorDict._new_unsafe(group, batch_size=agent_shape, device=self.device),
            STATE: torch.from_numpy(one(tr.state)),
            DONE: done,
            TERMINATED: terminated,
            TRUNCATED: truncated,
        }
        return TensorDict._new_unsafe(root, batch_size=bs, device=self.device)

    def _merge(self, rows: np.ndarray, tr: Transition | None) -> Transition:
        """The last transition of every sub-env, with ``tr`` at ``rows``; sub-envs not at ``rows``
        (finished, waiting for their reset) keep their last state with zero reward and events.
        When ``rows`` are all sub-envs, ``tr`` itself (the core returns fresh arrays)."""
        last = self._last
        if last is None or (tr is not None and len(rows) == self.core.n_sites):
            return tr
        out = Transition(
            observation=last.observation.copy(),
            action_mask=last.action_mask.copy(),
            state=last.state.copy(),
            events={k: np.zeros_like(v) for k, v in last.events.items()},
            terminated=last.terminated.copy(),
            truncated=last.truncated.copy(),
            present=None if last.present is None else last.present.copy(),
        )
        if tr is None:
            return out
        for name in ("observation", "action_mask", "state", "terminated", "truncated", "present"):
            if getattr(tr, name) is not None:
                getattr(out, name)[rows] = getattr(tr, name)
        for k, v in tr.events.items():
            out.events[k][rows] = v
        return out

    def _reset_which(self, tensordict: TensorDictBase | None) -> np.ndarray:
        n_sites = self.core.n_sites
        if tensordict is None or self._last is None:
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
        rows = np.flatnonzero(self._reset_which(tensordict))
        seeds = [episode_seed(self._base_seed, int(b), int(self._episodes[b])) for b in rows]
        self._episodes[rows] += 1
        self._last = self._merge(rows, self.core.reset(rows, seeds))
        return self._pack(self._last, with_reward=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        n_sites = self.core.n_sites
        actions = tensordict.get((GROUP, ACTION)).reshape(n_sites, self.n_agents).cpu().numpy()
        rows = np.flatnonzero(~(self._last.terminated | self._last.truncated))
        if rows.size:
            self._last = self._merge(rows, self.core.step(rows, actions[rows]))
        else:  # every sub-env is done and waits for its reset
            self._last = self._merge(rows, None)
        return self._pack(self._last, with_reward=True)

    @classmethod
    def _complete_done(cls, done_spec: Composite, data: TensorDictBase) -> TensorDictBase:
        """``data`` as it is: :meth:`_pack` writes every done key at its spec's shape (the tests'
        ``check_env_specs`` checks it), so ``EnvBase``'s per-step search for missing ones finds none."""
        return data

    def _set_seed(self, seed: int | None) -> None:
        self._base_seed = 0 if seed is None else int(seed)
        self._episodes[:] = 0
        self._last = None

    def transition(self, b: int) -> Transition:
        """Sub-env ``b``'s latest transition: what the policy acts on next."""
        if self._last is None:
            raise RuntimeError("ConstructionTorchEnv.transition: no episode under way (reset the env first)")
        return self._last.row(b)

    def running_seed(self, b: int) -> int:
        """The seed of sub-env ``b``'s episode under way (the one its latest reset started)."""
        if self._episodes[b] == 0:
            raise RuntimeError(f"ConstructionTorchEnv.running_seed: sub-env {b} has no episode under way (reset the env first)")
        return episode_seed(self._base_seed, b, int(self._episodes[b]) - 1)

    @property
    def sites(self) -> list:
        """The underlying :class:`~arl.envs.site.Site` objects, one per batch entry."""
        return self.core.sites


def make_env(
    name_or_config: str | Path | Mapping[str, Any] | SiteConfig = "site10x100",
    batch_size: Sequence[int] | torch.Size = (),
    device: Any = "cpu",
    reward: str | Path | Mapping[str, Any] | None = DEFAULT_REWARD,
    team: bool = False,
    **overrides: Any,
) -> EnvBase:
    """The TorchRL multi-agent env of a scenario (name, YAML path, mapping or config), with the
    reward terms of ``reward`` (a shipped reward name such as ``"hierarchical"``, a reward YAML or a
    terms mapping; ``None``: the bare env, whose reward is zero) and, with ``team``, the root team
    reward.

    ``overrides`` are scenario fields, nested sections as mappings, e.g.
    ``make_env("site_small", batch_size=(4,), faults={"downtime_fraction": 0.2})``.
    """
    env = ConstructionTorchEnv(load_scenario(name_or_config, **overrides), batch_size=batch_size, device=device)
    if reward is None:
        return env
    from ..transforms import with_reward  # the reward transforms live with the experiment code

    return with_reward(env, reward_config(reward), team=team)
