"""A trained Q-network as an allocation :class:`~arl.algos.base.Policy` for the shared harness.

It acts greedily on the robots' own observations, with illegal actions masked out -- exactly what
each robot would run on board. It uses nothing but ``ctx.observation`` and ``ctx.action_mask``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from tensordict.nn import TensorDictModule

from ..envs.config import ConfigError
from .base import DecisionContext, Policy
from .iql import build_qnet


class LearnedPolicy(Policy):
    learns = True

    def __init__(self, qnet: TensorDictModule) -> None:
        self.net = qnet.module

    @classmethod
    def from_checkpoint(cls, path: str | Path, config_cls: type, n_agents: int, n_obs: int, n_actions: int) -> "LearnedPolicy":
        """Rebuild the networks a checkpoint was trained with; check they fit this env."""
        from ..train import read_checkpoint

        blob = read_checkpoint(path)
        meta = blob["meta"]
        cfg = config_cls(**meta["algo_cfg"])
        if meta["n_obs"] != n_obs or meta["n_actions"] != n_actions:
            raise ConfigError(
                f"checkpoint: {path} was trained with {meta['n_obs']} observations and {meta['n_actions']} actions, "
                f"this env has {n_obs} and {n_actions} (use the same obs and decision settings)"
            )
        if not cfg.share_params and meta["n_agents"] != n_agents:
            raise ConfigError(
                f"checkpoint: {path} holds {meta['n_agents']} independent networks, this env has {n_agents} robots "
                "(independent networks need the same team size; shared ones run on any)"
            )
        qnet = build_qnet(cfg, meta["n_agents"] if not cfg.share_params else n_agents, n_obs, n_actions)
        qnet.load_state_dict(blob["policy"])
        return cls(qnet)

    @torch.no_grad()
    def act(self, ctx: DecisionContext) -> np.ndarray:
        values = self.net(torch.tensor(ctx.observation))  # copies: the context's arrays are read-only
        values = values.masked_fill(~torch.tensor(ctx.action_mask), -torch.inf)
        return values.argmax(-1).numpy()
