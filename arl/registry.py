"""Name -> allocation method. Adding one = its file in ``algos/`` + one line here + one YAML in
``configs/algo/`` (the YAML's fields are its config dataclass's fields)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from .algos.base import Policy
from .algos.baselines.auction import AuctionConfig, AuctionPolicy
from .algos.baselines.cbba import CBBAConfig, CBBAPolicy
from .algos.baselines.greedy import GreedyConfig, GreedyPolicy
from .algos.baselines.lookahead import LookaheadConfig, LookaheadPolicy
from .algos.baselines.planner import PlannerConfig, PlannerPolicy
from .algos.baselines.ptq import PTQConfig, PTQPolicy
from .algos.baselines.random import RandomConfig, RandomPolicy
from .algos.iql import IQL, IQLConfig
from .algos.qmix import Mixer, MixerConfig
from .algos.learned import LearnedPolicy
from .algos.learner import EnvDims, Learner
from .envs.config import ConfigError, SiteConfig
from .envs.schema import build


@dataclass(frozen=True)
class AlgorithmSpec:
    policy: type[Policy]  # what acts in the harness
    config: type  # its config dataclass (the fields of configs/algo/<name>.yaml)
    learns: bool = False  # trained by `arl train`; evaluated from a checkpoint
    needs_state: bool = False  # uses global information (centralized)
    defaults: tuple[tuple[str, Any], ...] = ()  # config values that define this variant (only set here)
    learner: type[Learner] | None = None  # what `arl train` trains (algos/learner.py); None for rule-based methods


ALGORITHMS: dict[str, AlgorithmSpec] = {
    "random": AlgorithmSpec(RandomPolicy, RandomConfig),
    "greedy": AlgorithmSpec(GreedyPolicy, GreedyConfig),
    "ptq": AlgorithmSpec(PTQPolicy, PTQConfig),
    "planner": AlgorithmSpec(PlannerPolicy, PlannerConfig, needs_state=True),
    "lookahead": AlgorithmSpec(LookaheadPolicy, LookaheadConfig, needs_state=True),
    "auction": AlgorithmSpec(AuctionPolicy, AuctionConfig),
    "cbba": AlgorithmSpec(CBBAPolicy, CBBAConfig),
    "iql": AlgorithmSpec(LearnedPolicy, IQLConfig, learns=True, defaults=(("share_params", False),), learner=IQL),
    "iql_shared": AlgorithmSpec(LearnedPolicy, IQLConfig, learns=True, defaults=(("share_params", True),), learner=IQL),
    "vdn": AlgorithmSpec(LearnedPolicy, MixerConfig, learns=True, defaults=(("share_params", False), ("mixer", "vdn")), learner=Mixer),
    "qmix": AlgorithmSpec(LearnedPolicy, MixerConfig, learns=True, needs_state=True, defaults=(("share_params", False), ("mixer", "qmix")), learner=Mixer),
}


def algorithm_config(name: str, params: Mapping[str, Any], prefix: str = "algo") -> Any:
    """The validated config dataclass of algorithm ``name`` from a mapping of its fields. The fields
    that define a registered variant (``iql_shared``'s ``share_params``, ``vdn``'s ``mixer``) are set
    here and nowhere else; giving another value names the algorithm to choose instead."""
    if name not in ALGORITHMS:
        raise ConfigError(f"{prefix}.name: {name!r} unknown (allowed: {', '.join(ALGORITHMS)})")
    spec = ALGORITHMS[name]
    fixed = dict(spec.defaults)
    for key, value in params.items():
        if key in fixed and value != fixed[key]:
            same = [n for n, s in ALGORITHMS.items() if s.config is spec.config and dict(s.defaults).get(key) == value]
            raise ConfigError(
                f"{prefix}.{key}: fixed to {fixed[key]!r} by {name!r}"
                + (f" (for {value!r} choose algo={same[0]})" if same else "")
            )
    return build(spec.config, {**params, **fixed}, prefix)


def make_policy(
    name: str,
    params: Mapping[str, Any] | None = None,
    checkpoint: str | Path | None = None,
    site: SiteConfig | None = None,
) -> Policy:
    """A fresh policy of algorithm ``name``; learned ones load ``checkpoint`` for the env of ``site``."""
    cfg = algorithm_config(name, params or {})
    spec = ALGORITHMS[name]
    if not spec.learns:
        return spec.policy(cfg)
    if checkpoint is None or site is None:
        raise ConfigError(f"checkpoint: required to evaluate the learned algorithm {name!r} (a .pt file from arl train)")
    from .envs.core import BatchCore

    return LearnedPolicy.from_checkpoint(checkpoint, spec.learner, spec.config, EnvDims.of(BatchCore(site)))
