"""The interface between ``arl train`` and a learning algorithm.

The trainer (``arl/train.py``) collects frames with :attr:`Learner.collect_policy`, hands them to
:meth:`Learner.observe`, calls :meth:`Learner.update` once per collection, evaluates
:meth:`Learner.actor` through the shared harness and checkpoints :meth:`Learner.state_dict`. It
reads no field of an algorithm's config: the learner owns its networks, loss, optimizer, replay
(or rollout) storage, target updates and exploration schedule. Adding a learner is one file with
its config dataclass and a :class:`Learner` subclass, one line in ``arl/registry.py`` and one YAML in
``configs/algo/``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn
from torchrl.data import Composite

from ..envs.core import BatchCore, MixtureCore


class TrainingError(RuntimeError):
    """Training cannot go on (non-finite loss or gradient, bad checkpoint)."""


@dataclass(frozen=True)
class EnvDims:
    """The sizes of the env a learner trains on (and a checkpoint was trained on)."""

    n_agents: int
    n_obs: int
    n_actions: int
    state_size: int
    action_spec: Composite | None = None  # the env's unbatched full action spec (group "agents"); training only
    padded: bool = False  # some agent slots may hold no robot (("agents", "present") says which); training only
    slots: tuple[tuple[int, ...], ...] = ()  # (K, F) observation indices of each candidate slot's features (none without s_task)
    context: tuple[int, ...] = ()  # the observation indices of every other feature
    speed: int | None = None  # the observation index of the robot's relative speed, which tells its class (none without s_class)

    @classmethod
    def of(cls, core: BatchCore | MixtureCore, action_spec: Composite | None = None) -> "EnvDims":
        """The sizes of the env over ``core`` (its robots, observation, actions, global state) and
        its observation's slot layout and class column."""
        slots, context = core.slot_layout()
        return cls(core.n_robots, core.obs_size, core.n_actions, core.state_size, action_spec, core.padded,
                   tuple(map(tuple, slots.tolist())), tuple(context.tolist()), core.speed_column())


class Learner(ABC):
    """A learning algorithm as the trainer sees it."""

    team_reward: bool = False  # trains on the root team reward (the env gets a TeamReward transform)
    needs_state: bool = False  # reads the env's global state

    @abstractmethod
    def __init__(self, cfg: Any, dims: EnvDims) -> None:
        """Build networks, loss, optimizer and storage for an env of ``dims``."""

    @property
    @abstractmethod
    def collect_policy(self) -> TensorDictModuleBase:
        """The exploring policy the collector runs (reads observations and masks, writes actions)."""

    @abstractmethod
    def observe(self, frames: TensorDictBase) -> None:
        """Take one collection's frames, shaped (sites, steps), and advance the exploration schedule."""

    @abstractmethod
    def update(self) -> dict[str, float]:
        """Train on what was observed; return ``train/...`` metrics. Raises :class:`TrainingError`
        on a non-finite loss or gradient."""

    @property
    @abstractmethod
    def updates(self) -> int:
        """Optimizer steps taken so far."""

    @abstractmethod
    def progress(self) -> dict[str, float]:
        """Schedule values to log (e.g. ``train/epsilon``)."""

    @abstractmethod
    def actor(self) -> nn.Module:
        """The greedy acting network: observations ``(..., n_agents, n_obs)`` -> action scores
        ``(..., n_agents, n_actions)``; the harness masks illegal actions and takes the argmax."""

    @abstractmethod
    def actor_state(self) -> dict[str, Any]:
        """What a shipped checkpoint (``best.pt``) holds: the acting network's weights."""

    @classmethod
    @abstractmethod
    def load_actor(cls, cfg: Any, trained: EnvDims, env: EnvDims, state: dict[str, Any], path: Path) -> nn.Module:
        """Rebuild :meth:`actor` from :meth:`actor_state` of a run on ``trained`` for an env of
        ``env``; raise ``ConfigError`` naming ``path`` when it cannot run there."""

    @abstractmethod
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue training exactly (networks, optimizer, storage, schedules)."""

    @abstractmethod
    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore :meth:`state_dict`."""
