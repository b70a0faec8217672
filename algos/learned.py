"""A trained acting network as an allocation :class:`~arl.algos.base.Policy` for the shared harness.

It acts greedily on the robots' own observations (the highest action score of any learner's
:meth:`~arl.algos.learner.Learner.actor`), with illegal actions masked out -- exactly what each robot
would run on board. It uses nothing but ``ctx.observation`` and ``ctx.action_mask``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from ..envs.config import ConfigError
from .base import DecisionContext, Policy
from .collection import torch_threads
from .learner import EnvDims, Learner


class LearnedPolicy(Policy):
    learns = True

    def __init__(self, actor: nn.Module) -> None:
        self.net = actor

    @classmethod
    def from_checkpoint(cls, path: str | Path, learner: type[Learner], config_cls: type, env: EnvDims) -> "LearnedPolicy":
        """Rebuild the acting network a checkpoint of ``learner`` holds; check it fits the env."""
        from ..train import read_checkpoint

        blob = read_checkpoint(path)
        meta = blob["meta"]
        if meta["n_obs"] != env.n_obs or meta["n_actions"] != env.n_actions:
            raise ConfigError(
                f"checkpoint: {path} was trained with {meta['n_obs']} observations and {meta['n_actions']} actions, "
                f"this env has {env.n_obs} and {env.n_actions} (use the same obs and decision settings)"
            )
        trained = EnvDims(meta["n_agents"], meta["n_obs"], meta["n_actions"], meta.get("state_size", env.state_size))
        return cls(learner.load_actor(config_cls(**meta["algo_cfg"]), trained, env, blob["policy"], Path(path)))

    @torch.no_grad()
    def act(self, ctx: DecisionContext) -> np.ndarray:
        """Greedy actions, on one thread: a batch of a few robots gains nothing from intra-op
        threads, and on a machine whose cores are busy they make each call 10-100x slower."""
        with torch_threads(1):
            values = self.net(torch.tensor(ctx.observation))  # copies: the context's arrays are read-only
            values = values.masked_fill(~torch.tensor(ctx.action_mask), -torch.inf)
            return values.argmax(-1).numpy()
