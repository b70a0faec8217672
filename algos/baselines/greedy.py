"""``greedy``: each deciding robot takes its own nearest offered task (decentralized, myopic).

Information used: the robot's own candidate slots and their estimated completion times (travel to
the best depot, its queue, carrying, handling), its battery. No coordination: two robots may pick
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
        site = ctx.site
        actions = default_actions(ctx, self.cfg.recharge_below)
        eta = np.where(ctx.action_mask[:, : site.k], site.offer_eta, np.inf)
        take = takes_tasks(ctx, self.cfg.recharge_below)
        actions[take] = eta[take].argmin(axis=1)
        return actions
