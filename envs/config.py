"""Typed scenario configuration of the construction site, with validation and YAML loading.

Every physical number of the simulator is a field here (SI units), with its default and a one-line
doc. A scenario YAML in ``configs/env/`` overrides any subset; ``load_scenario`` merges it and
``validate`` rejects out-of-range values with the field's full name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import yaml

from ..configs import CONFIG_ROOT, shipped
from .schema import ConfigError, apply, build, param, section, validate

__all__ = ["ConfigError", "SiteConfig", "config_to_dict", "load_scenario", "scenario_names", "validate"]

SCENARIO_DIR = CONFIG_ROOT / "env"


@dataclass
class RobotConfig:
    radius: float = param(0.3, gt=0)  # robot footprint radius (m)
    mass: float = param(20.0, gt=0)  # robot mass without a block (kg)
    max_speed: float = param(1.5, gt=0)  # speed limit (m/s)
    max_accel: float = param(1.0, gt=0)  # acceleration limit of the velocity controller (m/s^2)
    battery_capacity: float = param(6000.0, gt=0)  # usable battery energy (J)
    reach: float = param(2.1, gt=0)  # horizontal reach of the placing arm from the placing pose (m)
    battery_reserve: float = param(0.05, ge=0, lt=1)  # fraction of capacity a task must leave to reach a charger


@dataclass
class FleetConfig:
    """A second robot class: the last ``n_heavy`` robots are slow heavy carriers, the others the
    standard robot of ``env.robot``, whose payload limit is the structure's block mass."""

    n_heavy: int = param(0, ge=0)  # heavy carriers among the n_robots
    heavy_speed: float = param(1.0, gt=0)  # their speed limit (m/s)
    heavy_accel: float = param(0.6, gt=0)  # their acceleration limit (m/s^2)
    heavy_battery: float = param(9000.0, gt=0)  # their usable battery energy (J)
    heavy_payload: float = param(20.0, gt=0)  # the heaviest block they can carry (kg)
    heavy_mass: float = param(35.0, gt=0)  # their mass without a block (kg)


@dataclass
class EnergyConfig:
    rolling_coeff: float = param(0.05, ge=0)  # rolling-resistance coefficient (dimensionless)
    drive_efficiency: float = param(0.8, gt=0, le=1)  # battery-to-wheel efficiency (0, 1]
    lift_efficiency: float = param(0.7, gt=0, le=1)  # battery-to-lift efficiency (0, 1]
    idle_power: float = param(5.0, ge=0)  # electronics power while a robot is on (W)
    gravity: float = param(9.81, ge=0)  # (m/s^2)


@dataclass
class SiteLayoutConfig:
    size: float = param(24.0, gt=0)  # side of the square site (m)
    n_depots: int = param(4, ge=1)  # block depots, spread along the site edges
    depot_capacity: int = param(1, ge=1)  # robots a depot serves at once; the rest queue
    depot_supply: str = param("all", choices=("all", "nearest", "typed"))  # which depots stock a block: all | nearest (one, by carry path) | typed (those stocking its type)
    n_chargers: int = param(4, ge=1)  # chargers, in the site corners first
    charger_capacity: int = param(2, ge=1)  # robots a charger serves at once
    charge_power: float = param(200.0, gt=0)  # charging rate (W)
    clearance: float = param(0.35, ge=0)  # gap between structure footprint and a placing pose (m)


@dataclass
class BlockConfig:
    n_types: int = param(1, ge=1, le=16)  # block types; with site.depot_supply=typed depot d stocks type d mod n_types
    assignment: str = param("layer", choices=("layer", "stripes", "random"))  # each block's type: layer (z mod n) | stripes ((x + y) mod n) | random
    seed: int = param(0, ge=0)  # of the random assignment
    heavy_mass: float = param(0.0, ge=0)  # > 0: blocks of the last type weigh this (kg), and only robots with the payload carry them


@dataclass
class DeliveryConfig:
    """Material deliveries (``arl.envs.deliveries``): each depot starts with a share of the blocks
    it supplies and receives the rest in batches over the episode, on a schedule drawn from
    ``seed``, so tasks appear over time. ``initial`` 1 (the default) stocks everything at once."""

    initial: float = param(1.0, ge=0, le=1)  # share of each depot's blocks in stock at the start [0, 1]
    batch: int = param(10, ge=1)  # blocks per delivery
    interval: float = param(30.0, gt=0)  # mean time between two deliveries to one depot (s); gaps drawn uniformly in [0.5, 1.5] x interval
    seed: int = param(0, ge=0)  # of the schedule (fixed per scenario: every episode gets the same deliveries)


@dataclass
class TaskConfig:
    pick_time: float = param(2.0, ge=0)  # time to load a block at a depot (s)
    place_time: float = param(3.0, ge=0)  # time to place a block on the ground layer (s)
    lift_time_per_layer: float = param(1.0, ge=0)  # extra placing time per layer of height (s)
    wait_time: float = param(2.0, gt=0)  # how long a robot that rejects all candidates waits (s)


@dataclass
class PhysicsConfig:
    dt: float = param(0.1, gt=0)  # physics substep (s)
    max_interval: float = param(10.0, gt=0)  # longest simulated time between two decision epochs (s)
    arrive_radius: float = param(0.25, gt=0)  # distance at which a waypoint counts as reached (m)


@dataclass
class DecisionConfig:
    n_candidates: int = param(8, ge=1)  # K candidate task slots offered to a deciding robot
    offer: str = param("mixed", choices=("eta", "priority", "mixed"))  # how the K slots are filled: eta | priority | mixed
    tie_break: str = param("eta", choices=("eta", "index"))  # who wins a task accepted twice at once: eta | index


@dataclass
class FaultConfig:
    downtime_fraction: float = param(0.0, ge=0, lt=1)  # target long-run share of time each robot is down [0, 1)
    mean_repair_time: float = param(20.0, gt=0)  # mean duration of one breakdown (s)
    permanent_fraction: float = param(0.0, ge=0, le=1)  # share of robots that fail for good at a random time [0, 1]
    comm_dropout: float = param(0.0, ge=0, le=1)  # probability that a robot misses one global broadcast [0, 1]
    sensor_noise: float = param(0.0, ge=0)  # std of Gaussian noise on local observations (m, m/s, fraction)


@dataclass
class ObsConfig:
    use_local: bool = True  # include s_local (own state, neighbours, depot, charger)
    use_task: bool = True  # include s_task (K candidate slots, current task)
    use_global: bool = True  # include s_global (broadcast progress vector)
    use_classes: bool = False  # include s_class (own speed class and payload, each slot's block type and mass); off: the layout the shipped checkpoints know
    use_deliveries: bool = False  # include s_delivery (blocks still to be delivered, time to the next delivery, each slot's depot stock); off: the layout the shipped checkpoints know
    use_rivals: bool = False  # include s_rival (per slot: how much sooner another robot could reach its depot, from when and where its errand ends; what share of the others could); off: the layout the shipped checkpoints know
    use_backlog: bool = False  # include s_backlog (the unclaimed heavy blocks against the up robots able to lift them: what a heavy carrier weighs before it takes a light block); off: the layout the shipped checkpoints know
    broadcast_period: float = param(5.0, gt=0)  # seconds between global-progress broadcasts
    n_near_robots: int = param(3, ge=0)  # nearest other robots in s_local
    n_near_blocks: int = param(3, ge=0)  # nearest placed blocks in s_local
    n_layer_bins: int = param(8, ge=1)  # per-layer progress entries (layers beyond are merged into the last)


@dataclass
class EpisodeConfig:
    time_limit: float | None = param(None, gt=0)  # fixed limit (s); None derives it from the physics
    time_limit_factor: float = param(3.0, gt=0)  # limit = factor x lower bound on completion time


@dataclass
class SiteConfig:
    """The whole scenario: structure, team, site layout, physics, faults, observations. Rewards are
    not part of the scenario: they are computed from its event signals (``arl.envs.rewards``)."""

    name: str = "custom"  # scenario name
    structure: str = "box5x5x4"  # shipped structure name or path to a structure YAML
    n_robots: int = param(10, ge=1)  # team size
    robot: RobotConfig = section(RobotConfig)
    fleet: FleetConfig = section(FleetConfig)
    energy: EnergyConfig = section(EnergyConfig)
    site: SiteLayoutConfig = section(SiteLayoutConfig)
    blocks: BlockConfig = section(BlockConfig)
    deliveries: DeliveryConfig = section(DeliveryConfig)
    task: TaskConfig = section(TaskConfig)
    physics: PhysicsConfig = section(PhysicsConfig)
    decision: DecisionConfig = section(DecisionConfig)
    faults: FaultConfig = section(FaultConfig)
    obs: ObsConfig = section(ObsConfig)
    episode: EpisodeConfig = section(EpisodeConfig)


SLOW_RATIO = 0.999  # heavy carriers slower than this share of the standard robots' speed can be told apart by it


def slow_heavy_carriers(cfg: SiteConfig) -> bool:
    """Whether the fleet's heavy carriers, if it has any, are slower than :data:`SLOW_RATIO` of its
    standard robots' speed (what tells the two classes apart in the observation's s_class)."""
    return cfg.fleet.n_heavy == 0 or cfg.fleet.heavy_speed < SLOW_RATIO * cfg.robot.max_speed


def scenario_names() -> list[str]:
    """Names of the scenarios shipped in ``configs/env/``."""
    return shipped("env")


def load_scenario(name_or_config: str | Path | Mapping[str, Any] | SiteConfig, **overrides: Any) -> SiteConfig:
    """Build a validated :class:`SiteConfig` from a scenario name, a YAML path, a mapping or a config.

    ``overrides`` are applied last; nested sections are given as mappings,
    e.g. ``faults={"downtime_fraction": 0.2}``.
    """
    base: SiteConfig | None = None
    if isinstance(name_or_config, SiteConfig):
        base, data = name_or_config, {}
    elif isinstance(name_or_config, Mapping):
        data = name_or_config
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
    cfg = build(SiteConfig, data, "env", base)
    return validate(apply(cfg, overrides, "env"), "env")


def config_to_dict(cfg: SiteConfig) -> dict[str, Any]:
    """Plain nested dict of a config (for logging and saving)."""
    return dataclasses.asdict(cfg)
