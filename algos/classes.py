"""``algo.nets: class``: one set of Q-networks per robot class (standard robots, heavy carriers).

Each robot's action values come from its class's set, the class read from the robot's relative
speed in its own observation (the first feature of s_class: 1 for a standard robot, below
:data:`~arl.envs.config.SLOW_RATIO` for a heavy carrier; the env declares the column,
``EnvDims.speed``). So a robot still acts on board on its own observation, and what robot 9
learns as a heavy carrier (e.g. by imitating a demonstrator) gets no gradient from the rows where
robot 9 is a standard robot, and the other way round.
"""

from __future__ import annotations

from typing import Callable

import torch
from torch import nn

from ..envs.config import SLOW_RATIO

HEAVY_BELOW = (1.0 + SLOW_RATIO) / 2  # the routing threshold, midway: float32 rounding cannot cross it


class ByClass(nn.Module):
    """Two sets of Q-networks on inputs ``(..., n_agents, n_obs)``: the rows whose column ``speed``
    lies in ``(0, HEAVY_BELOW)`` take ``heavy``'s values, the others ``standard``'s (an absent agent
    slot of a padded env, whose observation is zero, counts as standard; it has one legal action
    and no loss). Both sets run on every row; the other class's outputs are discarded and get no
    gradient."""

    def __init__(self, standard: nn.Module, heavy: nn.Module, speed: int) -> None:
        super().__init__()
        self.standard, self.heavy, self.speed = standard, heavy, speed

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        speed = x[..., self.speed : self.speed + 1]
        return torch.where((speed > 0) & (speed < HEAVY_BELOW), self.heavy(x), self.standard(x))


def per_set(net: nn.Module, wrap: Callable[[nn.Module], nn.Module]) -> nn.Module:
    """``wrap`` applied to each set of networks of ``net``: both sets of a :class:`ByClass`
    (routed as before), else ``net`` itself."""
    if isinstance(net, ByClass):
        return ByClass(wrap(net.standard), wrap(net.heavy), net.speed)
    return wrap(net)
