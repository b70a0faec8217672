"""Name -> allocation method. Adding one = its file in ``algos/`` + one line here + one YAML in
``configs/algo/`` (the YAML's fields are its config dataclass's fields)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from .algos.base import Policy
from .algos.baselines.auction import AuctionConfig, AuctionPolicy
from .algos.baselines.greedy import GreedyConfig, GreedyPolicy
from .algos.baselines.planner import PlannerConfig, PlannerPolicy
from .algos.baselines.ptq import PTQConfig, PTQPolicy
from .algos.baselines.random import RandomConfig, RandomPolicy
from .algos.iql import IQL, IQLConfig
from .algos.qmix import Mixer, MixerConfig
from .algos.learned import LearnedPolicy
from .envs.config import ConfigError, SiteConfig


@dataclass(frozen=True)
class AlgorithmSpec:
    policy: type[Policy]  # what acts in the harness
    config: type  # its config dataclass (the fields of configs/algo/<name>.yaml)
    learns: bool = False  # trained by `arl train`; evaluated from a checkpoint
    needs_state: bool = False  # uses global information (centralized)
    defaults: tuple[tuple[str, Any], ...] = ()  # config values that define this variant
    learner: type | None = None  # the training-time modules (networks, loss, target) of a learner


ALGORITHMS: dict[str, AlgorithmSpec] = {
    "random": AlgorithmSpec(RandomPolicy, RandomConfig),
    "greedy": AlgorithmSpec(GreedyPolicy, GreedyConfig),
    "ptq": AlgorithmSpec(PTQPolicy, PTQConfig),
    "planner": AlgorithmSpec(PlannerPolicy, PlannerConfig, needs_state=True),
    "auction": AlgorithmSpec(AuctionPolicy, AuctionConfig),
    "iql": AlgorithmSpec(LearnedPolicy, IQLConfig, learns=True, learner=IQL),
    "iql_shared": AlgorithmSpec(LearnedPolicy, IQLConfig, learns=True, defaults=(("share_params", True),), learner=IQL),
    "vdn": AlgorithmSpec(LearnedPolicy, MixerConfig, learns=True, defaults=(("mixer", "vdn"),), learner=Mixer),
    "qmix": AlgorithmSpec(LearnedPolicy, MixerConfig, learns=True, needs_state=True, defaults=(("mixer", "qmix"),), learner=Mixer),
}


def check_field(value: Any, f: dataclasses.Field, key: str) -> Any:
    """Validate one config value against its dataclass field (type, range, choices)."""
    kind = str(f.type)
    if kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(f"{key}: must be true or false, got {value!r}")
        return value
    if kind == "str":
        choices = f.metadata.get("choices")
        if not isinstance(value, str) or (choices and value not in choices):
            raise ConfigError(f"{key}: {value!r} not allowed (allowed: {', '.join(choices or ['a string'])})")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (kind == "int" and not isinstance(value, int)):
        raise ConfigError(f"{key}: must be {'an integer' if kind == 'int' else 'a number'}, got {value!r}")
    low, high = f.metadata.get("range", (0.0, float("inf")))
    if not low <= value <= high:
        raise ConfigError(f"{key}: must be in [{low}, {high}], got {value!r}")
    return float(value) if kind == "float" else value


def algorithm_config(name: str, params: Mapping[str, Any], prefix: str = "algo") -> Any:
    """The validated config dataclass of algorithm ``name`` from a mapping of its fields."""
    if name not in ALGORITHMS:
        raise ConfigError(f"{prefix}.name: {name!r} unknown (allowed: {', '.join(ALGORITHMS)})")
    spec = ALGORITHMS[name]
    fields = {f.name: f for f in dataclasses.fields(spec.config)}
    values = dict(spec.defaults)
    for key, value in params.items():
        if key not in fields:
            raise ConfigError(f"{prefix}.{key}: unknown field of {name!r} (allowed: {', '.join(fields) or 'none'})")
        values[key] = check_field(value, fields[key], f"{prefix}.{key}")
    return spec.config(**values)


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
    from .envs.core import EnvCore

    core = EnvCore(site)
    return LearnedPolicy.from_checkpoint(checkpoint, spec.config, core.site.n, core.obs.size, core.site.actions.n)
