"""Shipped configuration: the Hydra config groups, scenarios and structures (installed as ``arl.configs``).

``CONFIG_ROOT`` is the one place code finds them: this package's own folder, the same in a
checkout, an editable install and an installed wheel.
"""

from pathlib import Path

CONFIG_ROOT = Path(__file__).resolve().parent
