"""The construction-site simulator, imported as ``arl.envs``.

The simulation core (structure, config, layout, faults, site, observations, rewards) and the
PettingZoo env import no torch; the TorchRL env (``make_env``, ``ConstructionTorchEnv``) is loaded
on first use.
"""

from typing import Any

from .config import ConfigError, SiteConfig, load_scenario, scenario_names
from .pettingzoo_env import ConstructionEnv
from .site import Site
from .structure import Structure, StructureError, load_structure, shipped_structures

_TORCH = {"make_env", "ConstructionTorchEnv"}

__all__ = [
    "ConfigError",
    "ConstructionEnv",
    "ConstructionTorchEnv",
    "Site",
    "SiteConfig",
    "Structure",
    "StructureError",
    "load_scenario",
    "load_structure",
    "make_env",
    "scenario_names",
    "shipped_structures",
]


def __getattr__(name: str) -> Any:
    if name in _TORCH:
        from . import torchrl_env

        return getattr(torchrl_env, name)
    raise AttributeError(f"module 'arl.envs' has no attribute {name!r}")
