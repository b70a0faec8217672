"""``auction``: a sequential single-item auction among the deciding robots (a market baseline).

In each round every deciding robot without a task bids its lowest estimated completion time over
the offered tasks not yet sold; the lowest bid heard wins that task. Rounds repeat until no bids
remain. It is decentralized: there is no planner, but bids travel over the same unreliable network,
so each bid is lost with probability ``faults.comm_dropout`` (a robot whose bid is lost sits the
round out; a round in which every bid is lost ends the auction and the rest wait). Information used
(context fields): each robot's own ``offers``, ``offer_eta``, ``battery`` and the mask, the bids it
hears, ``comm_dropout``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base import BatteryRuleConfig, DecisionContext, Policy, default_actions, takes_tasks


@dataclass
class AuctionConfig(BatteryRuleConfig):
    pass


class AuctionPolicy(Policy):
    def __init__(self, cfg: AuctionConfig | None = None) -> None:
        self.cfg = cfg or AuctionConfig()
        self.rng = np.random.default_rng(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, ctx: DecisionContext) -> np.ndarray:
        n_slots = ctx.actions.k
        actions = default_actions(ctx, self.cfg)
        bidders = set(np.flatnonzero(takes_tasks(ctx, self.cfg)).tolist())
        eta = np.where(ctx.action_mask[:, :n_slots], ctx.offer_eta, np.inf)
        sold: set[int] = set()
        while bidders:
            bids = []
            for r in sorted(bidders):
                open_slots = [k for k in range(n_slots) if np.isfinite(eta[r, k]) and int(ctx.offers[r, k]) not in sold]
                if not open_slots:
                    continue
                best = min(open_slots, key=lambda k: eta[r, k])
                if self.rng.random() >= ctx.comm_dropout:
                    bids.append((eta[r, best], r, best))
            if not bids:
                break
            _, winner, slot = min(bids)
            actions[winner] = slot
            sold.add(int(ctx.offers[winner, slot]))
            bidders.discard(winner)
        return actions
