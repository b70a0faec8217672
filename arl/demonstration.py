"""Demonstrations during training: some of the collecting sites are driven by a rule-based method.

With ``train.demonstrator: NAME`` (a rule-based method of ``configs/algo/``, e.g. ``lookahead``)
the first ``train.demo_sites`` sites of every collection act by that method instead of by the
learner's exploring policy, in every collection that starts before ``train.demo_frames`` frames
have been collected (0: the whole run; the switch happens between collections, so the last
demonstrated one may end past ``demo_frames``). Each demonstrated site plays as the method does
in the evaluation harness: the method sees the same read-only
:class:`~arl.algos.base.DecisionContext` and is reset at every episode with the harness's policy
seed for that episode's site seed, so a demonstrated episode is the episode ``arl benchmark``
would play with that seed (with ``demo_robots: all``). With ``train.demo_scenarios: heavy`` a
demonstrated site is demonstrated only in the episodes whose scenario has heavy carriers
(``fleet.n_heavy > 0``); in its other episodes the learner acts there as on every other site, so
the demonstrator teaches where the learner trails it (heterogeneous fleets) and nowhere else.
With ``train.demo_robots: heavy`` only the heavy carriers of a demonstrated episode take the
demonstrator's actions (the standard robots act by the learner there too), so that with
``algo.nets: class`` the standard robots' networks never imitate; a centralized demonstrator then
plans as if the standard robots followed it too, which they do not. Every frame carries
``("agents", "demonstrated")``: true for the demonstrated robots, so a learner can add a
supervised term on them (the large-margin loss of DQfD, Hester et al., AAAI 2018:
``algo.demo_weight``) while its TD loss learns from them off-policy like from any other
transition. Demonstrated robots keep the learner's action values for its own choice in the frame
(no loss reads them; both recompute). Epsilon anneals over all frames, and
``train/return_per_step`` averages over both kinds of site.

Centralized training, decentralized execution: the demonstrator may be centralized (it only
shapes the data); the trained agents still act on their own observations.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from .algos.base import Policy, decision_context
from .envs.config import SiteConfig
from .envs.keys import AGENT_ACTION, AGENT_DEMONSTRATED
from .envs.torchrl_env import ConstructionTorchEnv
from .evaluation import policy_seed


DEMO_SCENARIOS = ("all", "heavy")  # train.demo_scenarios: the scenarios a demonstrated site is demonstrated on
DEMO_ROBOTS = ("all", "heavy")  # train.demo_robots: the robots of a demonstrated episode that follow the demonstrator


def demonstrated_on(site_cfg: SiteConfig, scenarios: str, robots: str = "all") -> bool:
    """Whether a demonstrated site playing ``site_cfg`` is demonstrated (``scenarios``: one of
    :data:`DEMO_SCENARIOS`, ``robots``: one of :data:`DEMO_ROBOTS`; with heavy carriers only, a
    fleet without any has nothing to demonstrate)."""
    return (scenarios == "all" and robots == "all") or site_cfg.fleet.n_heavy > 0


class Demonstrated(TensorDictModuleBase):
    """The learner's exploring ``policy`` on every site, its actions replaced by those of a
    demonstrator (one ``make_policy()`` per site) on sites ``0 .. n_sites - 1`` while
    :attr:`active`, in the episodes whose scenario ``scenarios`` selects (:func:`demonstrated_on`),
    for the robots ``robots`` selects (every robot, or the heavy carriers); writes the
    ``demonstrated`` flag of every robot."""

    def __init__(self, policy: TensorDictModuleBase, env: ConstructionTorchEnv, make_policy: Callable[[], Policy],
                 n_sites: int, scenarios: str = "all", robots: str = "all") -> None:
        super().__init__()
        if not 0 < n_sites <= env.core.n_sites:
            raise ValueError(f"Demonstrated: n_sites must be in 1..{env.core.n_sites}, got {n_sites}")
        if scenarios not in DEMO_SCENARIOS:
            raise ValueError(f"Demonstrated: scenarios must be one of {DEMO_SCENARIOS}, got {scenarios!r}")
        if robots not in DEMO_ROBOTS:
            raise ValueError(f"Demonstrated: robots must be one of {DEMO_ROBOTS}, got {robots!r}")
        self.scenarios, self.robots = scenarios, robots
        self.policy = policy
        object.__setattr__(self, "env", env)  # read, not owned: not a submodule (nor in state_dict, .to(), .modules())
        self.demonstrators = [make_policy() for _ in range(n_sites)]
        self._seeds: list[int | None] = [None] * n_sites  # the episode seed each demonstrator was last reset for
        self.active = True
        self.in_keys = list(policy.in_keys)
        self.out_keys = [*policy.out_keys, AGENT_DEMONSTRATED]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.policy(tensordict)
        action = tensordict.get(AGENT_ACTION)
        flags = torch.zeros(action.shape, dtype=torch.bool)
        if self.active:
            action = action.clone()
            for b, demonstrator in enumerate(self.demonstrators):
                if demonstrated_on(self.env.sites[b].cfg, self.scenarios, self.robots):
                    self._act(b, demonstrator, action, flags)
            tensordict.set(AGENT_ACTION, action)
        tensordict.set(AGENT_DEMONSTRATED, flags)
        return tensordict

    def _act(self, b: int, demonstrator: Policy, action: torch.Tensor, flags: torch.Tensor) -> None:
        """Write the demonstrator's actions for the selected robots of site ``b`` into ``action``
        and set their ``flags``."""
        site = self.env.sites[b]
        seed = self.env.running_seed(b)
        if self._seeds[b] != seed:  # a new episode
            demonstrator.reset(policy_seed(seed))
            self._seeds[b] = seed
        tr = self.env.transition(b)
        n = site.n  # a padded env's absent slots keep the learner's (only legal) action
        tr = dataclasses.replace(tr, observation=tr.observation[:n], action_mask=tr.action_mask[:n])
        shown = np.asarray(demonstrator.act(decision_context(site, tr, demonstrator.needs_errands)))
        chosen = torch.from_numpy(site.scenario.heavy_carriers if self.robots == "heavy" else np.ones(n, dtype=bool))
        action[b, :n] = torch.where(chosen, torch.from_numpy(shown), action[b, :n])
        flags[b, :n] = chosen
