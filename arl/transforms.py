"""Hierarchical reward terms as TorchRL transforms over the env's per-robot event signals.

``R = tau + t + c`` (+ our optional energy penalty) is built by composing one transform per term
on the env, whose own reward is zero: each reads its event signal, adds its term to
``("agents", "reward")`` and records the term under ``("agents", "reward_terms", name)`` so logs
show every term. The terms are those of ``arl.envs.rewards``, which the PettingZoo env uses too.

The terms are composed in :class:`RewardTerms`, a ``Compose`` that hands the step's input to the env
as it is: ``Compose.inv`` copies it (to protect it from inverse transforms), a copy of every
step's input that these transforms, which have no inverse, never need.
"""

from __future__ import annotations

from typing import Any, Mapping

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Compose, EnvBase, Transform, TransformedEnv

from .envs import rewards
from .envs.keys import AGENT_REWARD, GROUP, REWARD, REWARD_TERMS, event_key, reward_term_key

TEAM_REWARD = REWARD  # the root reward key


class RewardTerm(Transform):
    """Adds one reward term (an :class:`arl.envs.rewards.Term`) to the per-robot reward and records
    it under ``("agents", "reward_terms", name)``."""

    def __init__(self, term: rewards.Term) -> None:
        self._event = event_key(term.event)
        self._record = reward_term_key(term.name)
        super().__init__(in_keys=[self._event], out_keys=[AGENT_REWARD, self._record])
        self.term = term

    @property
    def name(self) -> str:
        return self.term.name

    @property
    def weight(self) -> float:
        return self.term.weight

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        value = self.term.weight * next_tensordict.get(self._event)
        next_tensordict.set(AGENT_REWARD, next_tensordict.get(AGENT_REWARD) + value)
        next_tensordict.set(self._record, value)
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        tensordict_reset.set(self._record, torch.zeros_like(tensordict_reset.get(self._event)))
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        group = observation_spec[GROUP]
        event_spec = group[event_key(self.term.event)[1:]]
        if REWARD_TERMS not in group.keys():
            group[REWARD_TERMS] = Composite(shape=group.shape, device=group.device)
        group[REWARD_TERMS, self.term.name] = Unbounded(shape=event_spec.shape, device=event_spec.device)
        return observation_spec

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.term.name}: {self.term.event} x {self.term.weight})"


class TeamReward(Transform):
    """Adds the root ``"reward"``: the mean of the robots' rewards (for VDN / QMIX team losses)."""

    def __init__(self) -> None:
        super().__init__(in_keys=[AGENT_REWARD], out_keys=[TEAM_REWARD])

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        next_tensordict.set(TEAM_REWARD, next_tensordict.get(AGENT_REWARD).mean(-2))
        return next_tensordict

    def transform_reward_spec(self, reward_spec: Composite) -> Composite:
        reward_spec[TEAM_REWARD] = Unbounded(shape=(*reward_spec.shape, 1), device=reward_spec.device)
        return reward_spec


class RewardTerms(Compose):
    """The reward transforms of an env; none has an inverse, so the step's input goes to the env
    uncopied (none of them, nor the env, writes to it)."""

    def inv(self, tensordict: TensorDictBase) -> TensorDictBase:
        if any(t.in_keys_inv for t in self.transforms):
            raise TypeError(f"RewardTerms: holds transforms without inverse only, got {list(self.transforms)}")
        return tensordict


def reward_transform(terms: Mapping[str, Mapping[str, Any] | None], prefix: str = "reward.terms") -> RewardTerms:
    """``{term name: {its parameters}}`` -> one :class:`RewardTerm` per term, validated."""
    return RewardTerms(*(RewardTerm(term) for term in rewards.reward_terms(terms, prefix)))


def with_reward(env: EnvBase, terms: Mapping[str, Mapping[str, Any] | None], team: bool = False) -> TransformedEnv:
    """The env (whose own reward is zero) with the given reward terms (plus the root team reward)."""
    transform = reward_transform(terms)
    if team:
        transform.append(TeamReward())
    return TransformedEnv(env, transform)
