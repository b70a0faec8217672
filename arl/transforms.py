"""Hierarchical reward terms as TorchRL transforms over the env's per-robot event signals.

``R = tau + t + c`` (+ our optional energy penalty) is built by composing one transform per term
after :class:`ZeroReward`: each reads its event signal, adds its term to ``("agents", "reward")``
and records the term under ``("agents", "reward_terms", name)`` so logs show every term. The terms
are the pure functions of ``arl.envs.rewards``, the same ones the env's own reward uses.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Compose, EnvBase, Transform, TransformedEnv

from .envs import rewards
from .envs.config import ConfigError
from .envs.keys import AGENT_REWARD, GROUP, REWARD, REWARD_TERMS, event_key, reward_term_key

TEAM_REWARD = REWARD  # the root reward key


class ZeroReward(Transform):
    """Replaces the env's own reward with zeros, so the composed terms define the reward alone."""

    def __init__(self) -> None:
        super().__init__(in_keys=[], out_keys=[AGENT_REWARD])

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        next_tensordict.set(AGENT_REWARD, torch.zeros_like(next_tensordict.get(AGENT_REWARD)))
        return next_tensordict


class RewardTerm(Transform):
    """Adds ``fn(event, weight)`` to the per-robot reward and records it as a named term."""

    def __init__(self, name: str, event: str, fn: Callable[[Any, float], Any], weight: float) -> None:
        super().__init__(in_keys=[event_key(event)], out_keys=[AGENT_REWARD, reward_term_key(name)])
        self.name, self.event, self.fn, self.weight = name, event, fn, float(weight)

    def _term(self, td: TensorDictBase) -> torch.Tensor:
        return self.fn(td.get(event_key(self.event)), self.weight)

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        term = self._term(next_tensordict)
        next_tensordict.set(AGENT_REWARD, next_tensordict.get(AGENT_REWARD) + term)
        next_tensordict.set(reward_term_key(self.name), term)
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        tensordict_reset.set(reward_term_key(self.name), torch.zeros_like(tensordict_reset.get(event_key(self.event))))
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        group = observation_spec[GROUP]
        event_spec = group[event_key(self.event)[1:]]
        if REWARD_TERMS not in group.keys():
            group[REWARD_TERMS] = Composite(shape=group.shape, device=group.device)
        group[REWARD_TERMS, self.name] = Unbounded(shape=event_spec.shape, device=event_spec.device)
        return observation_spec

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name}: {self.event} x {self.weight})"


class TaskCompletionReward(RewardTerm):
    """The paper's task completion term: +tau per task the robot completed in the step."""

    def __init__(self, tau: float = 1.0) -> None:
        super().__init__("task_completion", "tasks_completed", rewards.task_completion, tau)


class TimeEfficiencyReward(RewardTerm):
    """The paper's time efficiency term: -k per simulated second of the step."""

    def __init__(self, k: float = 0.01) -> None:
        super().__init__("time_efficiency", "elapsed", rewards.time_efficiency, k)


class CollaborationReward(RewardTerm):
    """The paper's collaboration term: +lam x share of the structure completed in the step, by the
    team (``credit="team"``) or by the robot itself (``credit="individual"``)."""

    def __init__(self, lam: float = 10.0, credit: str = "team") -> None:
        if credit not in ("team", "individual"):
            raise ConfigError(f"reward.collaboration.credit: {credit!r} not allowed (allowed: team, individual)")
        event = "team_progress" if credit == "team" else "progress"
        super().__init__("collaboration", event, rewards.collaboration, lam)


class EnergyPenalty(RewardTerm):
    """Ours, off by default: -mu per joule the robot used in the step."""

    def __init__(self, mu: float = 1e-4) -> None:
        super().__init__("energy", "energy", rewards.energy_penalty, mu)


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


TERM_TYPES: dict[str, type[RewardTerm]] = {
    "task_completion": TaskCompletionReward,
    "time_efficiency": TimeEfficiencyReward,
    "collaboration": CollaborationReward,
    "energy": EnergyPenalty,
}


def reward_transform(terms: Mapping[str, Mapping[str, Any]], prefix: str = "reward.terms") -> Compose:
    """``{term name: {its parameters}}`` -> ``Compose(ZeroReward(), term, ...)``, validated."""
    parts: list[Transform] = [ZeroReward()]
    if not terms:
        raise ConfigError(f"{prefix}: give at least one term (allowed: {', '.join(TERM_TYPES)})")
    for name, params in terms.items():
        if name not in TERM_TYPES:
            raise ConfigError(f"{prefix}.{name}: unknown reward term (allowed: {', '.join(TERM_TYPES)})")
        try:
            parts.append(TERM_TYPES[name](**dict(params or {})))
        except TypeError as exc:
            raise ConfigError(f"{prefix}.{name}: bad parameters {dict(params or {})} ({exc})") from None
    return Compose(*parts)


def with_reward(env: EnvBase, terms: Mapping[str, Mapping[str, Any]], team: bool = False) -> TransformedEnv:
    """The env with its reward replaced by the given hierarchical terms (plus the root team reward)."""
    transform = reward_transform(terms)
    if team:
        transform.append(TeamReward())
    return TransformedEnv(env, transform)
