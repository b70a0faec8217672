"""``iql``: the paper's method -- one Deep Q-Network per robot, trained independently.

Each robot's network maps its own observation to K + 3 action values (``MultiAgentMLP`` with
``share_params=False``; ``iql_shared`` shares one network). ``QValueModule`` and ``EGreedyModule``
honour the action mask, so neither the greedy nor the exploring policy ever picks an illegal
action, and the target's max runs over legal next actions only. The target is TD(0) by default or
a multi-step one (``n_step``, ``n_step_unit``; ``algos/returns.py``), e.g. to the robot's next
decision. ``DQNLoss`` with a target network (soft or hard updates) trains all robots' networks at
once from one replay buffer; the loss of each robot depends only on its own transitions, which is
what makes them independent learners.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn
from torchrl.data import TensorDictReplayBuffer
from torchrl.modules import MultiAgentMLP, QValueModule
from torchrl.modules.models.multiagent import MultiAgentNetBase
from torchrl.objectives import DQNLoss, HardUpdate, LossModule, SoftUpdate, ValueEstimators

from ..envs.codes import Event
from ..envs.keys import (AGENT_ACTION, AGENT_ACTION_MASK, AGENT_DEMONSTRATED, AGENT_DONE, AGENT_OBSERVATION, AGENT_PRESENT,
                         AGENT_REWARD, AGENT_TERMINATED, GROUP, event_key)
from ..envs.config import SLOW_RATIO
from ..envs.schema import ConfigError, param
from .classes import ByClass, per_set
from .collection import EGreedy, collection_policy
from .encoders import ATTENTION_HEADS, ENCODERS, SLOT_WIDTH_DIVISOR, MultiAgentSlotNet, slot_width
from .learner import EnvDims, Learner, TrainingError
from .replay import CompactTensorStorage
from .returns import UNITS, multi_step

NETS = ("robot", "class")  # algo.nets: one set of networks, or one per robot class (algos/classes.py)
CLASS_NEEDS = (f"env.obs.use_classes: true and heavy carriers slower than the standard robots "
               f"(env.fleet.heavy_speed < {SLOW_RATIO} x env.robot.max_speed)")  # what nets: class reads the class from
ACTION_VALUE = (GROUP, "action_value")
CHOSEN_ACTION_VALUE = (GROUP, "chosen_action_value")
ELAPSED = ("next", *event_key(Event.ELAPSED))  # a transition's simulated seconds, shaped like the per-robot reward: gamma's exponent under discounting: time
DISCOUNT_EXPONENT = "discount_exponent"  # beside the reward a multi-step target sums: gamma's exponent at its bootstrap


@dataclass
class IQLConfig:
    share_params: bool = False  # one network for all robots (iql_shared) instead of one each
    nets: str = param("robot", choices=NETS)  # robot: the networks above | class: a set of them per robot class (standard robots, heavy carriers), told apart by the observation's relative speed (algos/classes.py)
    depth: int = param(2, ge=1, le=8)  # hidden layers
    num_cells: int = param(128, ge=4, le=4096)  # units per hidden layer
    lr: float = param(1e-3, ge=1e-7, le=1.0)  # Adam learning rate
    gamma: float = param(0.95, ge=0.0, le=1.0)  # discount per decision epoch, or per simulated second (discounting: time)
    discounting: str = param("epoch", choices=("epoch", "time"))  # epoch: gamma per step | time: gamma ** (step's seconds), the semi-MDP discount
    double_dqn: bool = True  # select the next action with the online network
    target_update: str = param("soft", choices=("soft", "hard"))  # soft | hard target updates
    tau: float = param(0.01, ge=0.0, le=1.0)  # soft target update rate
    hard_period: int = param(250, ge=1, le=10**9)  # updates between hard copies
    eps_init: float = param(1.0, ge=0.0, le=1.0)  # initial exploration rate
    eps_end: float = param(0.05, ge=0.0, le=1.0)  # final exploration rate
    eps_frames: int = param(20_000, ge=1, le=10**12)  # frames to anneal over
    batch_size: int = param(256, ge=1, le=10**7)  # transitions per update
    buffer_size: int = param(50_000, ge=1, le=10**9)  # replay capacity
    updates_per_batch: int = param(8, ge=1, le=10**6)  # updates per collected batch
    max_grad_norm: float = param(10.0, ge=0.0, le=1e9)  # gradient clipping
    encoder: str = param("mlp", choices=ENCODERS)  # mlp: over the flat observation | slots: shared slot encoder | attention: slots + slot attention (algos/encoders.py)
    n_step: int = param(1, ge=1, le=10**6)  # steps (of n_step_unit) a target sums rewards over before it bootstraps (algos/returns.py)
    n_step_unit: str = param("epoch", choices=UNITS)  # epoch: the site's decision epochs | decision: the robot's own decisions (per-robot rewards only)
    demo_weight: float = param(0.0, ge=0.0, le=1e6)  # weight of the large-margin loss on demonstrated decisions (train.demonstrator); 0: none
    demo_margin: float = param(0.1, ge=0.0, le=1e6)  # how far the demonstrated action's value must lead every other legal action's


class SharedNet(nn.Module):
    """The forward of a shared-parameter multi-agent network (``MultiAgentMLP``,
    :class:`~arl.algos.encoders.MultiAgentSlotNet`) on inputs ``(..., any n_agents, n_obs)``: every
    robot's row through the one network (torchrl's multi-agent networks insist on the team size
    they were built with, which a shared network does not depend on)."""

    def __init__(self, net: MultiAgentNetBase) -> None:
        if not net.share_params or net.centralized:
            raise ValueError(f"SharedNet: needs a shared, decentralized multi-agent network, got {net}")
        super().__init__()
        self.net = net

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        with self.net.params.to_module(self.net._empty_net, preserve_module_state=False):
            return self.net._empty_net(x)


def build_qnet(cfg: IQLConfig, dims: EnvDims) -> TensorDictModule:
    """The robots' Q-networks: observation -> action values, one per robot unless shared (and
    with ``nets: class`` one such set per robot class, :class:`~arl.algos.classes.ByClass`); an MLP, or with
    ``encoder: slots`` / ``attention`` a :class:`~arl.algos.encoders.SlotQNet` over the env's slot layout."""
    if cfg.nets == "class":
        if dims.speed is None:
            raise ConfigError(f"algo.nets: 'class' tells the robot classes by the relative speed in the observation's "
                              f"s_class, which needs {CLASS_NEEDS}")
        net: nn.Module = ByClass(_qnet(cfg, dims), _qnet(cfg, dims), dims.speed)
    else:
        net = _qnet(cfg, dims)
    return TensorDictModule(net, in_keys=[AGENT_OBSERVATION], out_keys=[ACTION_VALUE])


def _qnet(cfg: IQLConfig, dims: EnvDims) -> MultiAgentNetBase:
    """One set of the robots' Q-networks (see :func:`build_qnet`)."""
    if cfg.encoder != "mlp":
        if not dims.slots:
            raise ConfigError(f"algo.encoder: '{cfg.encoder}' needs the task slots in the observation (env.obs.use_task: true)")
        if cfg.encoder == "attention" and slot_width(cfg.num_cells) % ATTENTION_HEADS:
            raise ConfigError(f"algo.num_cells: {cfg.num_cells} gives slot embeddings {slot_width(cfg.num_cells)} wide, which "
                              f"the {ATTENTION_HEADS} attention heads of algo.encoder: 'attention' do not divide; allowed: "
                              f"multiples of {ATTENTION_HEADS * SLOT_WIDTH_DIVISOR}")
        return MultiAgentSlotNet(dims.n_agents, cfg.share_params, dims.slots, dims.context,
                                 dims.n_actions - len(dims.slots), cfg.num_cells, cfg.depth,
                                 attention=cfg.encoder == "attention")
    return MultiAgentMLP(n_agent_inputs=dims.n_obs, n_agent_outputs=dims.n_actions, n_agents=dims.n_agents,
                         centralized=False, share_params=cfg.share_params, depth=cfg.depth, num_cells=cfg.num_cells)


def large_margin_loss(values: torch.Tensor, mask: torch.Tensor, action: torch.Tensor, chosen: torch.Tensor,
                      margin: float) -> torch.Tensor:
    """DQfD's supervised loss (Hester et al., AAAI 2018), ``max_a [Q(s, a) + margin * (a != a_E)] - Q(s, a_E)``
    over the legal actions, averaged over the rows where ``chosen``: values ``(..., A)``, mask
    ``(..., A)``, demonstrated actions and ``chosen`` ``(...)``. Zero where the demonstrated action
    leads every other legal one by ``margin``; it pushes the greedy action towards the demonstrator's."""
    if not chosen.any():
        return values.sum() * 0.0
    target = values.gather(-1, action.unsqueeze(-1)).squeeze(-1)
    others = torch.ones_like(values).scatter(-1, action.unsqueeze(-1), 0.0) * margin
    best = torch.where(mask, values + others, torch.finfo(values.dtype).min).amax(-1)
    return (best - target)[chosen].mean()


def _as_tuple(key: str | tuple[str, ...]) -> tuple[str, ...]:
    return key if isinstance(key, tuple) else (key,)


def _acting(net: MultiAgentNetBase) -> nn.Module:
    """One set of Q-networks as it acts: a shared network as :class:`SharedNet`, others as they are."""
    return SharedNet(net) if net.share_params else net


class ValueLearner(Learner):
    """Q-networks, masked greedy and exploring policies, replay buffer, loss, optimizer and target
    updater: the machinery IQL, VDN and QMIX share. The hook surface is :meth:`make_loss`."""

    def __init__(self, cfg: IQLConfig, dims: EnvDims) -> None:
        self.cfg = cfg
        if dims.padded and not (cfg.share_params and not self.team_reward):
            raise ConfigError("train.scenarios: draws several team sizes, which only a learner with one shared network and "
                              f"per-robot rewards trains on (iql_shared); this one has "
                              f"{'a team reward' if self.team_reward else 'one network per robot'}")
        self.qnet = build_qnet(cfg, dims)
        action_spec = dims.action_spec
        self.policy = TensorDictSequential(
            self.qnet,
            QValueModule(
                action_value_key=ACTION_VALUE,
                out_keys=[AGENT_ACTION, ACTION_VALUE, CHOSEN_ACTION_VALUE],
                spec=action_spec,
                action_mask_key=AGENT_ACTION_MASK,
            ),
        )
        self.exploration = EGreedy(
            spec=action_spec,
            eps_init=cfg.eps_init,
            eps_end=cfg.eps_end,
            annealing_num_steps=cfg.eps_frames,
            action_key=AGENT_ACTION,
            action_mask_key=AGENT_ACTION_MASK,
        )
        self.explore = TensorDictSequential(self.policy, self.exploration)
        self.loss = self.make_loss(action_spec[AGENT_ACTION], dims.n_agents, dims.state_size)
        self.loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma)
        self.multi_step = cfg.n_step > 1 or cfg.n_step_unit != "epoch"
        if self.multi_step:
            self.loss.value_estimator.set_keys(steps_to_next_obs=self._exponent_key())
        elif cfg.discounting == "time":
            self.loss.value_estimator.set_keys(steps_to_next_obs=ELAPSED)
        if dims.padded:  # absent agent slots are no robot's transitions
            self.loss.loss_mask_key = AGENT_PRESENT
        if cfg.target_update == "soft":
            self.target = SoftUpdate(self.loss, tau=cfg.tau)
        else:
            self.target = HardUpdate(self.loss, value_network_update_interval=cfg.hard_period)
        self.optimizer = torch.optim.Adam(self.loss.parameters(), lr=cfg.lr)
        self.buffer = TensorDictReplayBuffer(storage=CompactTensorStorage(cfg.buffer_size), batch_size=cfg.batch_size)
        self._collect = collection_policy(self.explore)
        self._updates = 0

    def make_loss(self, action_spec, n_agents: int, state_size: int) -> LossModule:
        raise NotImplementedError

    # ------------------------------------------------------------------ Learner
    @property
    def collect_policy(self) -> TensorDictModuleBase:
        """The exploring policy as one module, per-robot networks as batched matmuls (same values and draws)."""
        return self._collect

    def observe(self, frames: TensorDictBase) -> None:
        """Store the window's transitions (with their multi-step targets' rewards and next states
        when ``n_step``/``n_step_unit`` ask for them) and advance epsilon by its frames."""
        if self.multi_step:
            frames = self.with_multi_step(frames)
        self.buffer.extend(frames.reshape(-1))
        self.exploration.step(frames.numel())

    def _exponent_key(self) -> tuple[str, ...]:
        return ("next", *_as_tuple(self.loss.tensor_keys.reward)[:-1], DISCOUNT_EXPONENT)

    def with_multi_step(self, frames: TensorDictBase) -> TensorDictBase:
        """``frames`` (sites, steps) with each transition's ``next`` taken from the step its
        multi-step target bootstraps after (per robot for per-robot entries; the site's own entries,
        which only a mixer reads, from the latest of its robots'), its reward replaced by the
        discounted sum up to there and gamma's exponent at the bootstrap stored beside it."""
        keys = self.loss.tensor_keys
        reward_key, done_key = ("next", *_as_tuple(keys.reward)), ("next", *_as_tuple(keys.done))
        reward = frames.get(reward_key)
        exponent = frames.get(ELAPSED) if self.cfg.discounting == "time" else torch.ones_like(reward)
        if self.cfg.n_step_unit == "decision":
            boundary = frames.get(("next", *AGENT_ACTION_MASK)).sum(-1, keepdim=True) > 1
        else:
            boundary = torch.ones_like(reward, dtype=torch.bool)
        target = multi_step(reward, exponent, frames.get(done_key), boundary, self.cfg.n_step, self.cfg.gamma)
        per_site = target.last.flatten(2).amax(-1)  # (sites, steps): the same for every robot unless unit is decision
        n_agents = frames.get(AGENT_OBSERVATION).shape[2]
        per_robot = target.last[..., 0] if target.last.ndim > 3 else per_site.unsqueeze(-1).expand(*per_site.shape, n_agents)
        out = frames.clone(False)
        for key, value in frames["next"].items(include_nested=True, leaves_only=True):
            index = per_robot if _as_tuple(key)[0] == GROUP else per_site
            index = index.reshape(*index.shape, *([1] * (value.ndim - index.ndim))).expand_as(value)
            out.set(("next", *_as_tuple(key)), value.gather(1, index))
        out.set(reward_key, target.reward)
        out.set(self._exponent_key(), target.exponent)
        return out

    def update(self) -> dict[str, float]:
        """``updates_per_batch`` TD updates on replayed batches, each followed by a target update."""
        losses = []
        params = list(self.loss.parameters())
        for _ in range(self.cfg.updates_per_batch):
            batch = self.buffer.sample()
            loss = self.loss(batch)["loss"]
            if self.cfg.demo_weight:
                loss = loss + self.cfg.demo_weight * self.demonstration_loss(batch)
            if not torch.isfinite(loss):
                raise TrainingError(f"non-finite loss {loss.item()} at update {self._updates} (key 'loss')")
            self.optimizer.zero_grad()
            loss.backward()
            norm = torch.nn.utils.clip_grad_norm_(params, self.cfg.max_grad_norm)
            if not torch.isfinite(norm):
                raise TrainingError(f"non-finite gradient norm at update {self._updates} (key 'grad_norm')")
            self.optimizer.step()
            self.target.step()
            self._updates += 1
            losses.append(loss.item())
        return {"train/loss": float(np.mean(losses)), "train/grad_norm": float(norm)}

    def demonstration_loss(self, batch: TensorDictBase) -> torch.Tensor:
        """:func:`large_margin_loss` of the online Q-networks on the batch's demonstrated decisions
        (rows with more than one legal action whose ``("agents", "demonstrated")`` flag is set; the
        trainer refuses ``demo_weight`` without a demonstrator, so the frames carry the flag)."""
        flags = batch.get(AGENT_DEMONSTRATED)
        mask = batch.get(AGENT_ACTION_MASK)
        values = self.qnet.module(batch.get(AGENT_OBSERVATION))
        return large_margin_loss(values, mask, batch.get(AGENT_ACTION), flags & (mask.sum(-1) > 1), self.cfg.demo_margin)

    @property
    def updates(self) -> int:
        return self._updates

    def progress(self) -> dict[str, float]:
        return {"train/epsilon": float(self.exploration.eps)}

    def actor(self) -> nn.Module:
        """The Q-network; a shared one as :class:`SharedNet`, which runs on any team (the trainer
        evaluates an agent trained over several team sizes on each)."""
        return per_set(self.qnet.module, _acting)

    def actor_state(self) -> dict[str, Any]:
        return self.qnet.state_dict()

    @classmethod
    def load_actor(cls, cfg: IQLConfig, trained: EnvDims, env: EnvDims, state: dict[str, Any], path: Path) -> nn.Module:
        """Independent networks need the team size they were trained with; a shared one runs on any."""
        if not cfg.share_params and trained.n_agents != env.n_agents:
            raise ConfigError(
                f"checkpoint: {path} holds {trained.n_agents} independent networks, this env has {env.n_agents} robots "
                "(independent networks need the same team size; shared ones run on any)"
            )
        if cfg.nets == "class" and env.speed is None:
            raise ConfigError(f"checkpoint: {path} holds class networks (algo.nets: class), which read the robot's relative "
                              f"speed in its observation: this env needs {CLASS_NEEDS}")
        qnet = build_qnet(cfg, env)
        qnet.load_state_dict(state)
        return qnet.module

    def state_dict(self) -> dict[str, Any]:
        return {
            "loss": self.loss.state_dict(),
            "exploration": self.exploration.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "buffer": self.buffer.state_dict(),
            "updates": self._updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.loss.load_state_dict(state["loss"])
        self.exploration.load_state_dict(state["exploration"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.buffer.load_state_dict(state["buffer"])
        self._updates = state["updates"]


class IQL(ValueLearner):
    """Independent DQN learners: each robot's TD loss on its own reward."""

    def make_loss(self, action_spec, n_agents: int, state_size: int) -> DQNLoss:
        loss = DQNLoss(self.policy, delay_value=True, double_dqn=self.cfg.double_dqn, action_space=action_spec)
        loss.set_keys(
            action_value=ACTION_VALUE,
            value=CHOSEN_ACTION_VALUE,
            action=AGENT_ACTION,
            reward=AGENT_REWARD,
            done=AGENT_DONE,
            terminated=AGENT_TERMINATED,
        )
        return loss
