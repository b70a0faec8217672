"""Typed scenario configuration of the construction site, with validation and YAML loading.

Every physical number of the simulator is a field here (SI units), with its default and a one-line
doc. A scenario YAML in ``configs/env/`` overrides any subset; ``load_scenario`` merges it and
``validate`` rejects out-of-range values with the field's full name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from ..configs import CONFIG_ROOT

SCENARIO_DIR = CONFIG_ROOT / "env"


class ConfigError(ValueError):
    """A scenario value is unknown or out of range; the message names the full key."""


@dataclass
class RobotConfig:
    radius: float = 0.3  # robot footprint radius (m)
    mass: float = 20.0  # robot mass without a block (kg)
    max_speed: float = 1.5  # speed limit (m/s)
    max_accel: float = 1.0  # acceleration limit of the velocity controller (m/s^2)
    battery_capacity: float = 6000.0  # usable battery energy (J)
    reach: float = 2.1  # horizontal reach of the placing arm from the placing pose (m)
    battery_reserve: float = 0.05  # fraction of capacity a task must leave to reach a charger


@dataclass
class EnergyConfig:
    rolling_coeff: float = 0.05  # rolling-resistance coefficient (dimensionless)
    drive_efficiency: float = 0.8  # battery-to-wheel efficiency (0, 1]
    lift_efficiency: float = 0.7  # battery-to-lift efficiency (0, 1]
    idle_power: float = 5.0  # electronics power while a robot is on (W)
    gravity: float = 9.81  # (m/s^2)


@dataclass
class SiteLayoutConfig:
    size: float = 24.0  # side of the square site (m)
    n_depots: int = 4  # block depots, spread along the site edges
    depot_capacity: int = 1  # robots a depot serves at once; the rest queue
    depot_supply: str = "all"  # which depots stock a block: all | nearest (one, by carry path)
    n_chargers: int = 4  # chargers, in the site corners first
    charger_capacity: int = 2  # robots a charger serves at once
    charge_power: float = 200.0  # charging rate (W)
    clearance: float = 0.35  # gap between structure footprint and a placing pose (m)


@dataclass
class TaskConfig:
    pick_time: float = 2.0  # time to load a block at a depot (s)
    place_time: float = 3.0  # time to place a block on the ground layer (s)
    lift_time_per_layer: float = 1.0  # extra placing time per layer of height (s)
    wait_time: float = 2.0  # how long a robot that rejects all candidates waits (s)


@dataclass
class PhysicsConfig:
    dt: float = 0.1  # physics substep (s)
    max_interval: float = 10.0  # longest simulated time between two decision epochs (s)
    arrive_radius: float = 0.25  # distance at which a waypoint counts as reached (m)


@dataclass
class DecisionConfig:
    n_candidates: int = 8  # K candidate task slots offered to a deciding robot
    offer: str = "mixed"  # how the K slots are filled: eta | priority | mixed
    tie_break: str = "eta"  # who wins a task accepted twice at once: eta | index


@dataclass
class FaultConfig:
    downtime_fraction: float = 0.0  # target long-run share of time each robot is down [0, 1)
    mean_repair_time: float = 20.0  # mean duration of one breakdown (s)
    permanent_fraction: float = 0.0  # share of robots that fail for good at a random time [0, 1]
    comm_dropout: float = 0.0  # probability that a robot misses one global broadcast [0, 1]
    sensor_noise: float = 0.0  # std of Gaussian noise on local observations (m, m/s, fraction)


@dataclass
class ObsConfig:
    use_local: bool = True  # include s_local (own state, neighbours, depot, charger)
    use_task: bool = True  # include s_task (K candidate slots, current task)
    use_global: bool = True  # include s_global (broadcast progress vector)
    broadcast_period: float = 5.0  # seconds between global-progress broadcasts
    n_near_robots: int = 3  # nearest other robots in s_local
    n_near_blocks: int = 3  # nearest placed blocks in s_local
    n_layer_bins: int = 8  # per-layer progress entries (layers beyond are merged into the last)


@dataclass
class EpisodeConfig:
    time_limit: float | None = None  # fixed limit (s); None derives it from the physics
    time_limit_factor: float = 3.0  # limit = factor x lower bound on completion time


@dataclass
class RewardWeights:
    tau: float = 1.0  # task completion: +tau per own completed task
    k: float = 0.01  # time efficiency: -k per elapsed simulated second
    lam: float = 10.0  # collaboration: +lam x team progress (fraction of the structure)
    credit: str = "team"  # collaboration credit: team | individual


@dataclass
class SiteConfig:
    """The whole scenario: structure, team, site layout, physics, faults, observations."""

    name: str = "custom"  # scenario name
    structure: str = "box5x5x4"  # shipped structure name or path to a structure YAML
    n_robots: int = 10  # team size
    robot: RobotConfig = field(default_factory=RobotConfig)
    energy: EnergyConfig = field(default_factory=EnergyConfig)
    site: SiteLayoutConfig = field(default_factory=SiteLayoutConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    decision: DecisionConfig = field(default_factory=DecisionConfig)
    faults: FaultConfig = field(default_factory=FaultConfig)
    obs: ObsConfig = field(default_factory=ObsConfig)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    reward: RewardWeights = field(default_factory=RewardWeights)


_POSITIVE = "> 0"
_NONNEG = ">= 0"
_UNIT_OPEN = "in [0, 1)"
_UNIT = "in [0, 1]"
_UNIT_POS = "in (0, 1]"
_AT_LEAST_1 = ">= 1"

_RULES: dict[str, str] = {
    "n_robots": _AT_LEAST_1,
    "robot.radius": _POSITIVE,
    "robot.mass": _POSITIVE,
    "robot.max_speed": _POSITIVE,
    "robot.max_accel": _POSITIVE,
    "robot.battery_capacity": _POSITIVE,
    "robot.reach": _POSITIVE,
    "robot.battery_reserve": _UNIT_OPEN,
    "energy.rolling_coeff": _NONNEG,
    "energy.drive_efficiency": _UNIT_POS,
    "energy.lift_efficiency": _UNIT_POS,
    "energy.idle_power": _NONNEG,
    "energy.gravity": _NONNEG,
    "site.size": _POSITIVE,
    "site.n_depots": _AT_LEAST_1,
    "site.depot_capacity": _AT_LEAST_1,
    "site.n_chargers": _AT_LEAST_1,
    "site.charger_capacity": _AT_LEAST_1,
    "site.charge_power": _POSITIVE,
    "site.clearance": _NONNEG,
    "task.pick_time": _NONNEG,
    "task.place_time": _NONNEG,
    "task.lift_time_per_layer": _NONNEG,
    "task.wait_time": _POSITIVE,
    "physics.dt": _POSITIVE,
    "physics.max_interval": _POSITIVE,
    "physics.arrive_radius": _POSITIVE,
    "decision.n_candidates": _AT_LEAST_1,
    "faults.downtime_fraction": _UNIT_OPEN,
    "faults.mean_repair_time": _POSITIVE,
    "faults.permanent_fraction": _UNIT,
    "faults.comm_dropout": _UNIT,
    "faults.sensor_noise": _NONNEG,
    "obs.broadcast_period": _POSITIVE,
    "obs.n_near_robots": _NONNEG,
    "obs.n_near_blocks": _NONNEG,
    "obs.n_layer_bins": _AT_LEAST_1,
    "episode.time_limit_factor": _POSITIVE,
    "reward.k": _NONNEG,
}
_CHOICES: dict[str, tuple[str, ...]] = {
    "decision.offer": ("eta", "priority", "mixed"),
    "site.depot_supply": ("all", "nearest"),
    "decision.tie_break": ("eta", "index"),
    "reward.credit": ("team", "individual"),
}


def _get(cfg: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        cfg = getattr(cfg, part)
    return cfg


def _ok(value: float, rule: str) -> bool:
    return {
        _POSITIVE: value > 0,
        _NONNEG: value >= 0,
        _UNIT_OPEN: 0 <= value < 1,
        _UNIT: 0 <= value <= 1,
        _UNIT_POS: 0 < value <= 1,
        _AT_LEAST_1: value >= 1,
    }[rule]


def validate(cfg: SiteConfig, prefix: str = "env") -> SiteConfig:
    """Check every ranged or enumerated field; raise :class:`ConfigError` naming the first bad one."""
    for key, rule in _RULES.items():
        value = _get(cfg, key)
        if not _ok(value, rule):
            raise ConfigError(f"{prefix}.{key}: must be {rule}, got {value!r}")
    for key, allowed in _CHOICES.items():
        value = _get(cfg, key)
        if value not in allowed:
            raise ConfigError(f"{prefix}.{key}: {value!r} not allowed (allowed: {', '.join(allowed)})")
    limit = cfg.episode.time_limit
    if limit is not None and limit <= 0:
        raise ConfigError(f"{prefix}.episode.time_limit: must be > 0 or null, got {limit!r}")
    return cfg


def _coerce(value: Any, hint: Any, key: str) -> Any:
    """Check a YAML/override scalar against the dataclass field type."""
    kinds = {"float": (int, float), "int": (int,), "bool": (bool,), "str": (str,)}
    hint = str(hint)
    if hint == "float | None":
        return None if value is None else _coerce(value, "float", key)
    allowed = kinds[hint]
    if (isinstance(value, bool) and hint != "bool") or not isinstance(value, allowed):
        raise ConfigError(f"{key}: must be {hint}, got {value!r}")
    return float(value) if hint == "float" else value


def _apply(obj: Any, updates: Mapping[str, Any], prefix: str) -> None:
    fields = {f.name: f for f in dataclasses.fields(obj)}
    for name, value in updates.items():
        key = f"{prefix}.{name}"
        if name not in fields:
            raise ConfigError(f"{key}: unknown field (allowed: {', '.join(fields)})")
        current = getattr(obj, name)
        if dataclasses.is_dataclass(current):
            if not isinstance(value, Mapping):
                raise ConfigError(f"{key}: must be a mapping of {', '.join(f.name for f in dataclasses.fields(current))}")
            _apply(current, value, key)
        else:
            setattr(obj, name, _coerce(value, fields[name].type, key))


def scenario_names() -> list[str]:
    """Names of the scenarios shipped in ``configs/env/``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_config: str | Path | Mapping[str, Any] | SiteConfig, **overrides: Any) -> SiteConfig:
    """Build a validated :class:`SiteConfig` from a scenario name, a YAML path, a mapping or a config.

    ``overrides`` are applied last; nested sections are given as mappings,
    e.g. ``faults={"downtime_fraction": 0.2}``.
    """
    if isinstance(name_or_config, SiteConfig):
        cfg, data = _from_dict(config_to_dict(name_or_config)), {}
    elif isinstance(name_or_config, Mapping):
        cfg, data = SiteConfig(), name_or_config
    else:
        path = Path(name_or_config)
        if path.suffix not in (".yaml", ".yml"):
            path = SCENARIO_DIR / f"{name_or_config}.yaml"
            if not path.exists():
                raise ConfigError(
                    f"env: scenario {str(name_or_config)!r} unknown (allowed: {', '.join(scenario_names())})"
                )
        if not path.exists():
            raise ConfigError(f"env: scenario file {path} not found")
        data = yaml.safe_load(path.read_text()) or {}
        if not isinstance(data, Mapping):
            raise ConfigError(f"env: scenario file {path} must hold a mapping")
        data = {k: v for k, v in data.items() if k != "defaults"}  # Hydra's schema line
        cfg = SiteConfig()
    _apply(cfg, data, "env")
    _apply(cfg, overrides, "env")
    return validate(cfg)


def _from_dict(data: Mapping[str, Any]) -> SiteConfig:
    cfg = SiteConfig()
    _apply(cfg, data, "env")
    return cfg


def config_to_dict(cfg: SiteConfig) -> dict[str, Any]:
    """Plain nested dict of a config (for logging and saving)."""
    return dataclasses.asdict(cfg)
