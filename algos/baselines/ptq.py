"""``ptq``: the paper's rule-based Prioritized Task Queue.

One global queue holds the open tasks ordered by priority: lower layers first, then row-major order
within a layer (row y, then column x) -- the task id order of the structure. Deciding robots are
served in robot-index order; each takes the highest-priority task still unassigned in this epoch
that it can do (offered to it and valid for its battery). It does not optimize distances.
Information used: the task priorities (the queue), each robot's own offers and battery.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import BatteryRuleConfig, DecisionContext, Policy, default_actions, takes_tasks


@dataclass
class PTQConfig(BatteryRuleConfig):
    pass


class PTQPolicy(Policy):
    def __init__(self, cfg: PTQConfig | None = None) -> None:
        self.cfg = cfg or PTQConfig()

    def act(self, ctx: DecisionContext) -> np.ndarray:
        site = ctx.site
        actions = default_actions(ctx, self.cfg.recharge_below)
        taken: set[int] = set()
        for r in np.flatnonzero(takes_tasks(ctx, self.cfg.recharge_below)):
            valid = np.flatnonzero(ctx.action_mask[r, : site.k])
            free = [k for k in valid if int(site.offers[r, k]) not in taken]
            if not free:
                continue
            best = min(free, key=lambda k: int(site.offers[r, k]))
            taken.add(int(site.offers[r, best]))
            actions[r] = best
        return actions
