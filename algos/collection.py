"""How training collects: the learner's exploring policy with its per-robot networks evaluated as
batched matrix products instead of through ``torch.vmap``, on one torch thread.

``MultiAgentMLP(share_params=False)`` (``iql``, ``vdn``, ``qmix``: one network per robot) runs its
MLP under ``torch.vmap`` over stacked parameters. vmap turns each ``Linear`` into a batched matmul
plus a bias add, but re-enters its machinery layer by layer on every call: at 8 sites x 10 robots
that overhead is about three quarters of the forward pass, and the forward pass is called once per
collected batch step. :class:`StackedMLP` does the same arithmetic on the same parameters (read
live, so every optimizer step is seen) without vmap; ``tests/test_collection.py`` checks that its
outputs equal vmap's bit for bit. The loss, target networks and evaluation keep the original
modules.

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

import torch
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torch import nn
from torchrl.modules import MultiAgentMLP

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


def collection_policy(policy: TensorDictModuleBase) -> TensorDictModuleBase:
    """``policy`` with every module over a :func:`stackable` network replaced by one over its
    :class:`StackedMLP` (same keys, same parameters); every other module is shared as it is."""
    if isinstance(policy, TensorDictSequential):
        return TensorDictSequential(*(collection_policy(m) for m in policy.module))
    if isinstance(policy, TensorDictModule) and stackable(policy.module):
        return TensorDictModule(StackedMLP(policy.module), in_keys=policy.in_keys, out_keys=policy.out_keys)
    return policy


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
