"""Shipped configuration: scenarios, structures, algorithms, rewards, faults (installed as ``arl.configs``)."""

from pathlib import Path


def config_dir() -> Path:
    """The folder of the shipped YAML configs: this package's own folder, wherever it is installed."""
    return Path(__file__).resolve().parent
