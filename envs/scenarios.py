"""Scenario distributions: a new scenario for every training episode (the generalist agents).

A distribution (``configs/scenario_distribution/NAME.yaml``, or one that ``extends`` another and
gives what differs) names a base scenario (``env``), a
structure distribution (``structures``, see :mod:`arl.envs.generators`), ``variants`` (mappings of
scenario fields, one drawn uniformly per episode: the features of a scenario, such as typed supply
with a heavy fleet) and ``choose`` (dotted scenario fields, each drawn uniformly from its list,
independently: depots, team size). Every draw also gets a random ``deliveries.seed`` and
``blocks.seed``. What a distribution may not change is what the agents' networks are sized by:
the observation and decision settings (``obs``, ``decision``: the caller's); the team sizes it
can draw are in ``team_sizes`` (an env over it needs them to fit its agents).

Generated structures are drawn with seeds from :data:`TRAIN_SEEDS` only; seeds below its start
are kept for evaluation, so a test split of generated structures (and every scenario of the
suite) is never trained on.
"""

from __future__ import annotations

import copy
import itertools
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from ..configs import config_file, shipped
from .config import ConfigError, SiteConfig, config_to_dict, load_scenario, slow_heavy_carriers
from .generators import StructureDistribution, load_distribution

TRAIN_SEEDS = (1000, 2**31)  # generator and schedule seeds of training draws: [lo, hi)
_FIXED = ("obs", "decision")  # sections that size the networks: never drawn


@dataclass(frozen=True)
class ScenarioDistribution:
    """Draws validated scenario configs (see the module docstring)."""

    name: str
    env: str
    structures: StructureDistribution
    variants: tuple[Mapping[str, Any], ...]
    choose: Mapping[str, tuple[Any, ...]]
    team_sizes: frozenset[int]  # every n_robots a draw can have
    heavy_fleets: bool  # whether some draw has heavy carriers (fleet.n_heavy > 0)
    slow_heavy: bool  # whether every draw's heavy carriers are slower than its standard robots (config.slow_heavy_carriers)

    def restricted(self, variants: Sequence[int]) -> "ScenarioDistribution":
        """The distribution with only the variants at ``variants`` (distinct indices into its
        list): a validation set of one kind of scenario, drawn the same way. ``team_sizes`` stays
        the whole distribution's, so an env over it is sized as for the whole (and ``heavy_fleets``
        too)."""
        bad = [i for i in variants if not 0 <= i < len(self.variants)]
        if bad or not variants or len(set(variants)) < len(variants):
            raise ConfigError(f"variants: distinct indices into the {len(self.variants)} variants of {self.name} "
                              f"(0..{len(self.variants) - 1}), got {list(variants)}")
        return replace(self, variants=tuple(self.variants[i] for i in variants))

    def sample(self, rng: np.random.Generator, like: SiteConfig | None = None) -> SiteConfig:
        """A scenario drawn from the distribution, with the observation and decision settings of
        ``like`` (the scenario the agents are built for)."""
        fields: dict[str, Any] = copy.deepcopy(dict(self.variants[int(rng.integers(len(self.variants)))]))
        for path, values in self.choose.items():
            _set(fields, path, values[int(rng.integers(len(values)))])
        lo, hi = TRAIN_SEEDS
        _set(fields, "deliveries.seed", int(rng.integers(lo, hi)))
        _set(fields, "blocks.seed", int(rng.integers(lo, hi)))
        fields["structure"] = self.structures.sample(rng, seeds=TRAIN_SEEDS)
        fields["name"] = f"{self.name}:{fields['structure']}"
        if like is not None:
            fields.update({k: v for k, v in config_to_dict(like).items() if k in _FIXED})
        return load_scenario(self.env, **fields)


def _set(fields: dict[str, Any], path: str, value: Any) -> None:
    *sections, key = path.split(".")
    for s in sections:
        fields = fields.setdefault(s, {})
    fields[key] = value


def distribution_from_dict(data: Any, where: str) -> ScenarioDistribution:
    """Validate ``{name, env, structures, variants?, choose?}``; every combination of a variant
    and the choices is checked by building its config once."""
    allowed = {"name", "env", "structures", "variants", "choose"}
    if not isinstance(data, Mapping) or not {"name", "env", "structures"} <= set(data) or set(data) - allowed:
        raise ConfigError(f"{where}: must be a mapping with 'name', 'env', 'structures' and optionally 'variants', 'choose'")
    variants = tuple(data.get("variants") or [{}])
    choose = {str(k): tuple(v) for k, v in (data.get("choose") or {}).items()}
    for i, variant in enumerate(variants):
        if not isinstance(variant, Mapping):
            raise ConfigError(f"{where}: variants[{i}] must be a mapping of scenario fields")
        for section in _FIXED:
            if section in variant:
                raise ConfigError(f"{where}: variants[{i}].{section}: not allowed (it sizes the agents' networks)")
    for path, values in choose.items():
        if path.split(".")[0] in _FIXED:
            raise ConfigError(f"{where}: choose.{path}: not allowed (it sizes the agents' networks)")
        if not values:
            raise ConfigError(f"{where}: choose.{path}: give at least one value")
    sizes, heavy, slow = set(), False, True
    for i, variant in enumerate(variants):  # every combination the distribution can draw
        for combo in itertools.product(*choose.values()):
            fields = copy.deepcopy(dict(variant))
            for path, value in zip(choose, combo):
                _set(fields, path, value)
            try:
                cfg = load_scenario(data["env"], **fields)
            except ConfigError as exc:
                picks = ", ".join(f"{p}={v!r}" for p, v in zip(choose, combo))
                raise ConfigError(f"{where}: variants[{i}] with {picks}: {exc}") from None
            sizes.add(cfg.n_robots)
            heavy |= cfg.fleet.n_heavy > 0
            slow &= slow_heavy_carriers(cfg)
    return ScenarioDistribution(str(data["name"]), str(data["env"]), load_distribution(str(data["structures"])),
                                variants, choose, frozenset(sizes), heavy, slow)


def _read(name_or_path: str | Path, seen: tuple[Path, ...] = ()) -> tuple[dict[str, Any], Path]:
    """A distribution file's mapping with its ``extends`` resolved: the named distribution's fields,
    replaced by this file's, ``choose`` merged field by field."""
    path = config_file(name_or_path, "scenario_distribution")
    if not path.exists():
        raise ConfigError(f"train.scenarios: {str(name_or_path)!r} not found (shipped: {', '.join(shipped('scenario_distribution'))})")
    data = yaml.safe_load(path.read_text())
    if not isinstance(data, Mapping) or "extends" not in data:
        return data, path
    if path.resolve() in seen:
        raise ConfigError(f"{path}: extends: {data['extends']!r} extends {path.name} again (a cycle)")
    base, _ = _read(str(data["extends"]), (*seen, path.resolve()))
    merged = {**base, **{k: v for k, v in data.items() if k != "extends"}}
    merged["choose"] = {**(base.get("choose") or {}), **(data.get("choose") or {})}
    return merged, path


def load_scenario_distribution(name_or_path: str | Path) -> ScenarioDistribution:
    """A shipped distribution (``configs/scenario_distribution/NAME.yaml``) or a YAML path; a file
    may ``extends: OTHER`` (a shipped name or path) and give only what differs."""
    data, path = _read(name_or_path)
    return distribution_from_dict(data, str(path))
