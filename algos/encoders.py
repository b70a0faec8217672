"""Q-networks that treat the K candidate task slots alike (``algo.encoder: slots``).

A plain MLP over the flat observation learns each slot position separately, so what it learns
about "a task 3 m away whose support is placed" in slot 2 does not carry over to slot 5, and the
ranking of tasks, which differs between structures, is learned K times. :class:`SlotQNet` embeds
every slot with one shared encoder, pools the embeddings (mean and max: a deep set, invariant to
the order of the slots) into the robot's context, and scores each slot with one shared head on
[context, slot embedding] (equivariant: permuting the slots permutes their values). Wait, recharge
and continue are scored from the context. The network knows only index arrays into the
observation (``ObservationBuilder.slot_layout``), never names of features or TensorDict keys.

With ``algo.encoder: attention`` a :class:`SlotAttention` block sits between the slot encoder and
the pooling: each slot's embedding is updated from the other slots and the robot's own features by
self-attention (a transformer block, Vaswani et al. 2017), so that how good a task is can depend on
which other tasks are on offer (a near depot that every slot shares, the one task whose support is
about to be placed) through pairwise comparisons the mean/max pooling cannot make. It is still
equivariant in the slots.

:class:`MultiAgentSlotNet` is its multi-agent form on torchrl's ``MultiAgentNetBase``: one network
per robot (vmapped over stacked parameters) or one shared.
"""

from __future__ import annotations

import math
from typing import Sequence

import torch
from torch import nn
from torchrl.modules import MLP
from torchrl.modules.models.multiagent import MultiAgentNetBase


SLOT_WIDTH_DIVISOR = 4  # slot embeddings and the slot head are num_cells / 4 wide: they run K times per robot
ATTENTION_HEADS = 4  # heads of the slot attention; its width (the slot embedding's) must be a multiple
ENCODERS = ("mlp", "slots", "attention")  # algo.encoder: mlp over the flat observation; the other two are SlotQNet


def slot_width(num_cells: int) -> int:
    """The width of the slot embeddings (and of the slot attention) of a network ``num_cells`` wide."""
    return max(1, num_cells // SLOT_WIDTH_DIVISOR)


class SlotAttention(nn.Module):
    """One pre-norm transformer block over the tokens [robot, slot 1..K]: slot embeddings
    ``(..., K, e)`` and the robot's context features ``(..., C)`` -> updated slot embeddings
    ``(..., K, e)``. Its feed-forward is a torchrl ``MLP`` (tanh, like every network here), and it
    has no final norm (the pooling and context encoder follow). Attention is written out (no fused
    kernel) so that it runs under the vmap of the multi-agent base."""

    def __init__(self, width: int, n_context: int, heads: int, device: torch.device | str | None = None) -> None:
        super().__init__()
        if width % heads:
            raise ValueError(f"SlotAttention: width {width} is not a multiple of heads {heads}")
        self.heads = heads
        self.robot_token = nn.Linear(n_context, width, device=device)
        self.attention_norm = nn.LayerNorm(width, device=device)
        self.qkv = nn.Linear(width, 3 * width, device=device)
        self.attention_out = nn.Linear(width, width, device=device)
        self.feedforward_norm = nn.LayerNorm(width, device=device)
        self.feedforward = MLP(in_features=width, out_features=width, depth=1, num_cells=2 * width, device=device)

    def forward(self, slots: torch.Tensor, context: torch.Tensor) -> torch.Tensor:
        tokens = torch.cat([self.robot_token(context).unsqueeze(-2), slots], dim=-2)  # (..., T, e)
        *lead, t, e = tokens.shape
        q, k, v = (part.reshape(*lead, t, self.heads, e // self.heads).transpose(-3, -2)  # (..., h, T, e/h)
                   for part in self.qkv(self.attention_norm(tokens)).chunk(3, dim=-1))
        weights = torch.softmax(q @ k.transpose(-2, -1) / math.sqrt(e // self.heads), dim=-1)
        mixed = (weights @ v).transpose(-3, -2).reshape(*lead, t, e)
        tokens = tokens + self.attention_out(mixed)
        tokens = tokens + self.feedforward(self.feedforward_norm(tokens))
        return tokens[..., 1:, :]


class SlotQNet(nn.Module):
    """Observation ``(..., n_obs)`` -> action values ``(..., K + n_other)``: the K slot values, then
    the other actions' (see the module docstring)."""

    def __init__(self, slots: Sequence[Sequence[int]], context: Sequence[int], n_other: int, num_cells: int,
                 depth: int, attention: bool = False, device: torch.device | str | None = None) -> None:
        super().__init__()
        # plain CPU attributes, not buffers: the multi-agent base stacks (and vmaps over) every
        # buffer, and builds its template network under the meta device, whose tensors hold no data
        self.slot_index = torch.as_tensor(slots, dtype=torch.long, device="cpu")
        self.context_index = torch.as_tensor(context, dtype=torch.long, device="cpu")
        f = self.slot_index.shape[1]
        d, e = num_cells, slot_width(num_cells)
        self.slot_encoder = MLP(in_features=f, out_features=e, depth=1, num_cells=e, activate_last_layer=True, device=device)
        self.attention = SlotAttention(e, len(context), ATTENTION_HEADS, device=device) if attention else None
        self.context_encoder = MLP(in_features=len(context) + 2 * e, out_features=d, depth=depth, num_cells=d,
                                   activate_last_layer=True, device=device)
        self.slot_head = MLP(in_features=d + e, out_features=1, depth=1, num_cells=e, device=device)
        self.other_head = nn.Linear(d, n_other, device=device)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        slots = self.slot_encoder(x[..., self.slot_index])  # (..., K, e)
        if self.attention is not None:
            slots = self.attention(slots, x[..., self.context_index])
        pooled = torch.cat([slots.mean(-2), slots.amax(-2)], dim=-1)
        context = self.context_encoder(torch.cat([x[..., self.context_index], pooled], dim=-1))  # (..., d)
        pairs = torch.cat([context.unsqueeze(-2).expand(*slots.shape[:-1], context.shape[-1]), slots], dim=-1)
        return torch.cat([self.slot_head(pairs).squeeze(-1), self.other_head(context)], dim=-1)


class MultiAgentSlotNet(MultiAgentNetBase):
    """:class:`SlotQNet` per robot (``share_params=False``) or one for all, on inputs
    ``(..., n_agents, n_obs)``."""

    def __init__(self, n_agents: int, share_params: bool, slots: Sequence[Sequence[int]], context: Sequence[int],
                 n_other: int, num_cells: int, depth: int, attention: bool = False,
                 device: torch.device | str | None = None) -> None:
        self.slots, self.context, self.n_other = slots, context, n_other
        self.num_cells, self.depth, self.attention = num_cells, depth, attention
        super().__init__(n_agents=n_agents, centralized=False, share_params=share_params, agent_dim=-2, device=device)

    def _build_single_net(self, *, device, **kwargs) -> SlotQNet:
        return SlotQNet(self.slots, self.context, self.n_other, self.num_cells, self.depth, self.attention, device=device)

    def _pre_forward_check(self, inputs: torch.Tensor) -> torch.Tensor:
        if inputs.shape[-2] != self.n_agents:
            raise ValueError(f"MultiAgentSlotNet: expected input with shape[-2]={self.n_agents}, got {tuple(inputs.shape)}")
        return inputs
