"""ARL-DTA: decentralized multi-agent RL for dynamic task allocation in robotic construction.

``arl.make_env`` builds the TorchRL multi-agent env; ``arl.envs.ConstructionEnv`` is the PettingZoo
env. Torch is imported only when a torch-based name is first used.
"""

from typing import Any

__version__ = "0.1.0"
__all__ = ["make_env"]


def __getattr__(name: str) -> Any:
    if name == "make_env":
        from .envs.torchrl_env import make_env

        return make_env
    raise AttributeError(f"module 'arl' has no attribute {name!r}")
