"""Multi-step value targets: each transition's reward summed over the steps up to the state its
target bootstraps on, and that state.

A site advances one decision epoch per env step, and every robot gets a transition at every step:
a busy robot's only legal action is ``continue``, so between two of its own decisions a robot
makes no choice. A TD(0) target then passes a task's reward back through every intermediate
``continue`` value, one bootstrap per epoch. Two counts of steps shorten that chain:

- ``unit="epoch"``: the target bootstraps ``n`` epochs ahead (the classical n-step return);
  the robots' later epochs include other robots' and exploration's choices.
- ``unit="decision"``: it bootstraps at the robot's ``n``-th next decision (a state where it has more
  than one legal action). For ``n = 1`` this is the semi-MDP (options) target of the robot's
  errand: every step it sums after the first is one of its forced ``continue``s, so the target
  holds no action of its own policy but the first, as TD(0) does.

Either way a target stops early at the end of its episode or of the collected window. With a step's
discount exponent ``e`` (1 per epoch, or its seconds for the semi-MDP discount), the target of
step ``t`` bootstrapping after step ``j`` is ``sum_{k=t..j} gamma^(E_k - E_t) r_k +
gamma^(E_{j+1} - E_t) V(s_{j+1})`` with ``E`` the exponents' running sum; :func:`multi_step`
returns the reward sum and the bootstrap exponent, which the TD(0) estimator raises gamma to.
"""

from __future__ import annotations

from typing import NamedTuple

import torch

UNITS = ("epoch", "decision")


class MultiStep(NamedTuple):
    """Per transition: the discounted reward sum, the discount exponent of the bootstrap and the
    index (along time) of the last step summed, whose next state the target bootstraps on."""

    reward: torch.Tensor
    exponent: torch.Tensor
    last: torch.Tensor


def _ahead(x: torch.Tensor, k: int, fill: float | bool) -> torch.Tensor:
    """``x`` (time on dim 1) shifted ``k`` steps back: entry ``t`` holds ``x[:, t + k]``, ``fill`` past the end."""
    pad = torch.full((x.shape[0], k, *x.shape[2:]), fill, dtype=x.dtype)
    return torch.cat([x[:, k:], pad], dim=1)


def multi_step(reward: torch.Tensor, exponent: torch.Tensor, done: torch.Tensor, boundary: torch.Tensor,
               n: int, gamma: float) -> MultiStep:
    """The ``n``-boundary targets of a window of transitions, all tensors shaped ``(sites, steps, ...)``
    alike: ``reward`` and discount ``exponent`` of each step, ``done`` where the step ended its episode,
    ``boundary`` where the step's next state counts towards ``n`` (every step for ``unit="epoch"``, the
    robot's next decision for ``"decision"``). A target stops after the step that reaches its ``n``-th
    boundary, ends the episode, or ends the window."""
    if n < 1:
        raise ValueError(f"multi_step: n must be at least 1, got {n}")
    steps = reward.shape[1]
    total = torch.zeros_like(reward, dtype=torch.float64)
    before = torch.zeros_like(total)  # exponent accumulated before the step being added
    start = torch.arange(steps).reshape(1, steps, *([1] * (reward.ndim - 2)))
    last = start.expand_as(reward).clone()
    count = torch.zeros_like(reward, dtype=torch.long)
    open_ = torch.ones_like(reward, dtype=torch.bool)
    reward64, exponent64 = reward.double(), exponent.double()
    for k in range(steps):
        r, e = _ahead(reward64, k, 0.0), _ahead(exponent64, k, 0.0)
        total += torch.where(open_, gamma ** before * r, 0.0)
        before += torch.where(open_, e, 0.0)
        last += (open_ & (k > 0)).long()
        count += (open_ & _ahead(boundary, k, False)).long()
        open_ &= ~(_ahead(done, k, False) | (count >= n) | (start + k >= steps - 1))  # the last: t + k ends the window
        if not open_.any():
            break
    return MultiStep(total.to(reward.dtype), before.to(reward.dtype), last)
