"""``greedy``: each deciding robot takes its own nearest offered task (decentralized, myopic).

Information used (context fields): the robot's own ``offers`` and their ``offer_eta`` (travel to
the best depot, its queue, carrying, handling), its ``battery`` and the mask. No coordination: two robots may pick
the same task and the env's tie-break settles it (the loser decides again at once).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import BatteryRuleConfig, DecisionContext, Policy, default_actions, takes_tasks


@dataclass
class GreedyConfig(BatteryRuleConfig):
    pass


class GreedyPolicy(Policy):
    def __init__(self, cfg: GreedyConfig | None = None) -> None:
        self.cfg = cfg or GreedyConfig()

    def act(self, ctx: DecisionContext) -> np.ndarray:
        actions = default_actions(ctx, self.cfg)
        eta = np.where(ctx.action_mask[:, : ctx.actions.k], ctx.offer_eta, np.inf)
        take = takes_tasks(ctx, self.cfg)
        actions[take] = eta[take].argmin(axis=1)
        return actions
