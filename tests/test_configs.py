"""The shipped algorithm YAMLs: each composes to its config dataclass's defaults, and shared
settings are declared once (configs/learner/dqn.yaml, configs/baseline/battery_rule.yaml)."""

import dataclasses

import pytest
import yaml

from arl.cli import _compose
from arl.configs import CONFIG_ROOT
from arl.registry import ALGORITHMS, algorithm_config
from omegaconf import OmegaConf


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_every_algorithm_yaml_composes_to_its_dataclass_defaults(name):
    params = OmegaConf.to_container(_compose([f"algo={name}"]).algo, resolve=True)
    assert params.pop("name") == name
    spec = ALGORITHMS[name]
    assert algorithm_config(name, params) == spec.config(**dict(spec.defaults))
    assert set(params) | set(dict(spec.defaults)) <= {f.name for f in dataclasses.fields(spec.config)}


def test_shared_settings_are_declared_once():
    shared = {
        "learner/dqn.yaml": yaml.safe_load((CONFIG_ROOT / "learner" / "dqn.yaml").read_text()),
        "baseline/battery_rule.yaml": yaml.safe_load((CONFIG_ROOT / "baseline" / "battery_rule.yaml").read_text()),
    }
    for path in sorted((CONFIG_ROOT / "algo").glob("*.yaml")):
        own = yaml.safe_load(path.read_text())
        for source, fields in shared.items():
            assert not set(own) & set(fields), f"{path.name} repeats fields of {source}"
        assert not {"share_params", "mixer"} & set(own), f"{path.name}: variant fields belong to the registry"
