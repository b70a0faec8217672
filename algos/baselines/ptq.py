"""``ptq``: the paper's rule-based Prioritized Task Queue.

One global queue holds the open tasks ordered by priority: lower layers first, then row-major order
within a layer (row y, then column x) -- the task id order of the structure. Deciding robots are
served in robot-index order; each takes the highest-priority task still unassigned in this epoch
that it can do (offered to it and valid for its battery). It does not optimize distances.
Information used (context fields): the queue (``task_queue``), each robot's own ``offers``,
``battery`` and the mask.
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
        actions = default_actions(ctx, self.cfg)
        place = np.empty(len(ctx.block_state), dtype=np.int64)  # queue position of each open block
        place[ctx.task_queue] = np.arange(len(ctx.task_queue))
        taken: set[int] = set()
        for r in np.flatnonzero(takes_tasks(ctx, self.cfg)):
            valid = np.flatnonzero(ctx.action_mask[r, : ctx.actions.k])
            free = [k for k in valid if int(ctx.offers[r, k]) not in taken]
            if not free:
                continue
            best = min(free, key=lambda k: place[ctx.offers[r, k]])
            taken.add(int(ctx.offers[r, best]))
            actions[r] = best
        return actions
