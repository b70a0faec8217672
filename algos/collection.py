"""How training collects: the learner's exploring policy as one module, with its per-robot networks
evaluated as batched matrix products instead of through ``torch.vmap``, on one torch thread.

``MultiAgentMLP(share_params=False)`` (``iql``, ``vdn``, ``qmix``: one network per robot) runs its
MLP under ``torch.vmap`` over stacked parameters. vmap turns each ``Linear`` into a batched matmul
plus a bias add, but re-enters its machinery layer by layer on every call: at 8 sites x 10 robots
that overhead is about three quarters of the forward pass, and the forward pass is called once per
collected batch step. :class:`StackedMLP` does the same arithmetic on the same parameters (read
live, so every optimizer step is seen) without vmap; ``tests/test_collection.py`` checks that its
outputs equal vmap's bit for bit. The loss, target networks and evaluation keep the original
modules.

The exploring policy of a value learner is three tensordict modules (Q-network, ``QValueModule``,
``EGreedyModule``) whose per-call bookkeeping (key lookups, output writes, spec expansion and
masking) cost about twice the forward pass itself at 8 sites x 10 robots. :class:`ExploringQPolicy`
does their tensor operations, in their order and with the same random draws, in one module; the
test compares training with it against training with the learner's own policy.

Collection's tensors have one row per robot of B sites (80 at 8 sites x 10 robots): too small for
torch's intra-op parallelism to pay. On the 2-core dev machine a policy call on two threads was
about 10% faster than on one while the machine was idle, and ten to twenty times slower while other
processes kept the cores busy (the threads then wait for each other), so :func:`single_threaded`
produces each batch on one thread, which costs little when idle and protects against the worst
case; the updates run with the trainer's ``train.threads``. Results do not depend on the thread
count (the tests compare runs).
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterable, Iterator, TypeVar

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn
from torchrl.envs.utils import ExplorationType, exploration_type
from torchrl.modules import EGreedyModule, MultiAgentMLP, QValueModule

from .classes import per_set

T = TypeVar("T")
ELEMENTWISE = (nn.Tanh, nn.ReLU, nn.ELU, nn.LeakyReLU, nn.Sigmoid, nn.Identity)  # act on each entry alone


def stackable(net: nn.Module) -> bool:
    """Whether ``net`` is a per-robot (unshared, decentralized) MultiAgentMLP of Linear layers and
    elementwise activations, the case :class:`StackedMLP` computes."""
    return (
        isinstance(net, MultiAgentMLP)
        and not net.share_params
        and not net.centralized
        and net.agent_dim == -2
        and all(isinstance(m, (nn.Linear, *ELEMENTWISE)) for m in net._empty_net)
    )


class StackedMLP(nn.Module):
    """The forward of a :func:`stackable` ``MultiAgentMLP``: inputs ``(..., n_agents, n_in)``, each
    robot's rows through its own weights as one batched ``matmul`` per layer."""

    def __init__(self, net: MultiAgentMLP) -> None:
        if not stackable(net):
            raise ValueError(f"StackedMLP: needs an unshared, decentralized MultiAgentMLP of Linear layers, got {net}")
        super().__init__()
        self.net = net

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        params = self.net.params
        h = x.movedim(-2, 0)  # (n_agents, ..., n_in)
        lead = h.shape[:-1]
        h = h.reshape(lead[0], -1, h.shape[-1])
        for i, layer in enumerate(self.net._empty_net):
            if isinstance(layer, nn.Linear):
                h = torch.matmul(h, params[str(i), "weight"].transpose(-1, -2)) + params[str(i), "bias"].unsqueeze(-2)
            else:
                h = layer(h)
        return h.reshape(*lead, h.shape[-1]).movedim(0, -2)


class EGreedy(EGreedyModule):
    """``EGreedyModule`` whose ``step(frames)`` gives the same epsilon with two torch calls instead
    of four per frame: the trainer steps it by every collected batch (1,280 frames at 8 sites x
    160 steps, about 13 ms in torch calls, a tenth of the policy's time in collection). The
    parent's per-frame update ``max(eps_end, eps - (eps_init - eps_end) / annealing_num_steps)``
    runs on numpy float32 scalars, which round as torch's float32 does."""

    def step(self, frames: int = 1) -> None:
        decrement = ((self.eps_init - self.eps_end) / self.annealing_num_steps).numpy()
        end, eps = self.eps_end.numpy(), self.eps.numpy().copy()
        for _ in range(frames):
            eps = np.maximum(end, eps - decrement)
        self.eps.data.copy_(torch.from_numpy(np.asarray(eps)))


class ExploringQPolicy(TensorDictModuleBase):
    """``TensorDictSequential(TensorDictSequential(qnet, qvalue), egreedy)`` as one module: the
    action values of ``net``, the masked greedy action with its value (``qvalue``'s outputs) and
    the epsilon-greedy replacement of the action (``egreedy``'s, reading its live ``eps``)."""

    def __init__(self, net: nn.Module, qnet: TensorDictModule, qvalue: QValueModule, egreedy: EGreedyModule) -> None:
        super().__init__()
        self.net = net
        self.egreedy = egreedy
        self.obs_key = qnet.in_keys[0]
        self.mask_key = qvalue.action_mask_key
        self.action_key, self.value_key, self.chosen_key = qvalue.out_keys
        self.in_keys = [self.obs_key, self.mask_key]
        self.out_keys = [self.value_key, self.action_key, self.chosen_key]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        mask = tensordict.get(self.mask_key)
        values = self.net(tensordict.get(self.obs_key))
        values = torch.where(mask, values, torch.finfo(values.dtype).min)
        action = torch.argmax(values, dim=-1)
        chosen = values.gather(-1, action.unsqueeze(-1))
        if exploration_type() in (ExplorationType.RANDOM, None):
            explore = torch.rand(action.shape, device=self.egreedy.eps.device) < self.egreedy.eps
            flat = torch.flatten(mask, 0, -2) if mask.ndim > 2 else mask
            random = torch.multinomial(flat.float(), 1).reshape(mask.shape[:-1])
            action = torch.where(explore, random, action)
        tensordict.set(self.value_key, values)
        tensordict.set(self.action_key, action)
        tensordict.set(self.chosen_key, chosen)
        return tensordict


def _value_policy_parts(policy: TensorDictModuleBase) -> tuple[TensorDictModule, QValueModule, EGreedyModule]:
    """The Q-network, ``QValueModule`` and ``EGreedyModule`` of a value learner's exploring policy."""
    parts: list[nn.Module] = []
    stack = [policy]
    while stack:
        module = stack.pop(0)
        if isinstance(module, TensorDictSequential):
            stack[:0] = list(module.module)
        else:
            parts.append(module)
    if len(parts) == 3:
        qnet, qvalue, egreedy = parts
        if (
            isinstance(qnet, TensorDictModule)
            and isinstance(qvalue, QValueModule)
            and isinstance(egreedy, EGreedyModule)
            and qvalue.action_space == "categorical"
            and qvalue.action_mask_key is not None
            and list(qnet.out_keys) == [qvalue.action_value_key]
            and egreedy.action_key == qvalue.out_keys[0]
            and egreedy.action_mask_key == qvalue.action_mask_key
        ):
            return qnet, qvalue, egreedy
    raise ValueError(
        "collection_policy: needs Q-network -> masked categorical QValueModule -> EGreedyModule on its action, "
        f"got {policy}"
    )


def collection_policy(policy: TensorDictModuleBase) -> ExploringQPolicy:
    """A value learner's exploring ``policy`` (Q-network, ``QValueModule``, ``EGreedyModule``) as one
    :class:`ExploringQPolicy` over the same parameters and exploration state, its network (each
    class's set of them with ``algo.nets: class``) as a :class:`StackedMLP` where :func:`stackable`."""
    qnet, qvalue, egreedy = _value_policy_parts(policy)
    net = per_set(qnet.module, lambda n: StackedMLP(n) if stackable(n) else n)
    return ExploringQPolicy(net, qnet, qvalue, egreedy)


@contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """torch's intra-op thread count set to ``n`` inside the block and restored after it."""
    before = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def single_threaded(batches: Iterable[T]) -> Iterator[T]:
    """The items of ``batches``, each produced with torch on one thread (what the caller does
    between items runs with its own setting)."""
    items = iter(batches)
    end = object()
    while True:
        with torch_threads(1):
            item = next(items, end)
        if item is end:
            return
        yield item
