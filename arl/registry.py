"""Name -> allocation method. Adding one = its file in ``algos/`` + one line here + one YAML in
``configs/algo/`` (the YAML's fields are its config dataclass's fields)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping

from .algos.base import Policy
from .algos.baselines.auction import AuctionConfig, AuctionPolicy
from .algos.baselines.greedy import GreedyConfig, GreedyPolicy
from .algos.baselines.planner import PlannerConfig, PlannerPolicy
from .algos.baselines.ptq import PTQConfig, PTQPolicy
from .algos.baselines.random import RandomConfig, RandomPolicy
from .envs.config import ConfigError


@dataclass(frozen=True)
class AlgorithmSpec:
    policy: type[Policy]
    config: type


ALGORITHMS: dict[str, AlgorithmSpec] = {
    "random": AlgorithmSpec(RandomPolicy, RandomConfig),
    "greedy": AlgorithmSpec(GreedyPolicy, GreedyConfig),
    "ptq": AlgorithmSpec(PTQPolicy, PTQConfig),
    "planner": AlgorithmSpec(PlannerPolicy, PlannerConfig),
    "auction": AlgorithmSpec(AuctionPolicy, AuctionConfig),
}


def algorithm_config(name: str, params: Mapping[str, Any], prefix: str = "algo") -> Any:
    """The validated config dataclass of algorithm ``name`` from a mapping of its fields."""
    if name not in ALGORITHMS:
        raise ConfigError(f"{prefix}.name: {name!r} unknown (allowed: {', '.join(ALGORITHMS)})")
    cls = ALGORITHMS[name].config
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key, value in params.items():
        if key not in fields:
            allowed = ", ".join(fields) or "none"
            raise ConfigError(f"{prefix}.{key}: unknown field of {name!r} (allowed: {allowed})")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{prefix}.{key}: must be a number, got {value!r}")
        low, high = fields[key].metadata.get("range", (0.0, float("inf")))
        if not low <= value <= high:
            raise ConfigError(f"{prefix}.{key}: must be in [{low}, {high}], got {value!r}")
    return cls(**{k: float(v) for k, v in params.items()})


def make_policy(name: str, params: Mapping[str, Any] | None = None) -> Policy:
    """A fresh policy of algorithm ``name`` with the given config fields."""
    return ALGORITHMS[name].policy(algorithm_config(name, params or {}))
