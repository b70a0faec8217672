"""Shipped configuration: the Hydra config groups, scenarios and structures (installed as ``arl.configs``).

``CONFIG_ROOT`` is the one place code finds them: this package's own folder, the same in a
checkout, an editable install and an installed wheel.
"""

from pathlib import Path

CONFIG_ROOT = Path(__file__).resolve().parent


def shipped(group: str) -> list[str]:
    """Names of the YAML files shipped in ``configs/<group>/``."""
    return sorted(p.stem for p in (CONFIG_ROOT / group).glob("*.yaml"))


def config_file(name_or_path: str | Path, group: str) -> Path:
    """The file a config name points to: a ``.yaml``/``.yml`` path as given, else the shipped
    ``configs/<group>/<name>.yaml`` (either may not exist: the caller says so in its own words)."""
    path = Path(name_or_path)
    return path if path.suffix in (".yaml", ".yml") else CONFIG_ROOT / group / f"{name_or_path}.yaml"
