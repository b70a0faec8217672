"""Generated structures: valid and buildable for every family, size and seed; the same seed gives
the same structure; specs, YAMLs and distributions name them; bad input gets one-line errors."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arl.envs.config import load_scenario
from arl.envs.generators import FAMILIES, MAX_DEPTH, StructureDistribution, generate, load_distribution, spec
from arl.envs.scenario import Scenario
from arl.envs.structure import StructureError, load_structure, structure_from_dict

SEEDED = sorted(name for name, f in FAMILIES.items() if f.seeded)


@st.composite
def generated(draw):
    """A seeded family with every parameter drawn from its declared range, and a seed."""
    family = FAMILIES[draw(st.sampled_from(SEEDED))]
    params = {p.name: draw(st.integers(p.lo, p.hi)) for p in family.params}
    return family.name, params | {"seed": draw(st.integers(0, 2**31 - 1))}


def _buildable(structure) -> Scenario:
    """The default robot on the default site builds it: the layout puts every block in reach of a
    placing pose (build_layout raises otherwise)."""
    scenario = Scenario(load_scenario("site10x100"), structure)
    assert scenario.layout.pose_reach.any(axis=1).all()
    return scenario


def test_there_are_at_least_six_seeded_families():
    assert len(SEEDED) >= 6


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(generated())
def test_every_generated_structure_is_valid_and_buildable(case):
    name, params = case
    canonical, cells = generate(name, params)
    structure = load_structure(canonical)
    assert structure.n_blocks == len(cells) > 0
    present = {tuple(c) for c in structure.cells.tolist()}
    assert all(z == 0 or (x, y, z - 1) in present for x, y, z in present)  # every block supported
    assert structure.cells[:, :2].min(axis=0).tolist() == [0, 0]  # the grid starts at the footprint
    nx, ny = structure.footprint
    x, y = structure.cells[:, 0], structure.cells[:, 1]
    assert np.minimum(np.minimum(x, nx - 1 - x), np.minimum(y, ny - 1 - y)).max() <= MAX_DEPTH
    _buildable(structure)


@pytest.mark.parametrize("name", SEEDED)
def test_the_same_seed_gives_the_same_structure_and_seeds_vary_it(name):
    first = [generate(name, {"seed": s})[1] for s in range(8)]
    again = [generate(name, {"seed": s})[1] for s in range(8)]
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    assert len({a.tobytes() for a in first}) > 1


def test_a_spec_names_the_structure_with_every_parameter_and_round_trips():
    structure = load_structure("gen:courtyard/seed:3/nx:9")
    family = FAMILIES["courtyard"]
    full = {p.name: p.default for p in family.params} | {"nx": 9, "seed": 3}
    assert structure.name == spec("courtyard", full)
    assert np.array_equal(load_structure(structure.name).cells, structure.cells)
    cfg = load_scenario("site10x100", structure="gen:courtyard/seed:3/nx:9")
    assert Scenario(cfg, load_structure(cfg.structure)).n_blocks == structure.n_blocks


def test_a_yaml_generator_takes_a_seed_and_fixed_shapes_keep_their_cells():
    a = structure_from_dict({"name": "a", "generator": {"type": "terrace", "seed": 5, "nx": 6}})
    assert np.array_equal(a.cells, load_structure("gen:terrace/nx:6/seed:5").cells)
    box = structure_from_dict({"name": "b", "generator": {"type": "box", "nx": 3, "ny": 2, "nz": 2}})
    assert box.cells.tolist() == [[x, y, z] for z in range(2) for y in range(2) for x in range(3)]
    pyramid = load_structure("pyramid7")
    assert pyramid.n_blocks == 49 + 25 + 9 + 1 and pyramid.n_layers == 4


@pytest.mark.parametrize(
    "text, message",
    [
        ("gen:dome", "generator.type 'dome' unknown (allowed: box, buildings, courtyard"),
        ("gen:courtyard/seed:x", "'seed:x' is not NAME:INTEGER"),
        ("gen:courtyard/nx:99", "generator.nx must be <= 16, got 99"),
        ("gen:courtyard/depth:2", "generator.depth is not a parameter of 'courtyard' (allowed: nx, ny, thickness"),
        ("gen:box/nx:3", "generator.ny missing for 'box'"),
        ("gen:box/nx:3/ny:3/nz:3/seed:1", "generator.seed is not a parameter of 'box'"),
    ],
)
def test_bad_specs_get_one_line_errors(text, message):
    with pytest.raises(StructureError) as err:
        load_structure(text)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_the_training_distribution_samples_valid_structures_reproducibly():
    dist = load_distribution("train")
    assert set(dist.families) == set(SEEDED)
    draws = [dist.sample(np.random.default_rng(7)) for _ in range(2)]
    assert draws[0] == draws[1]
    rng = np.random.default_rng(0)
    sizes = []
    for _ in range(40):
        structure = load_structure(dist.sample(rng))
        _buildable(structure)
        sizes.append(structure.n_blocks)
    assert 10 <= min(sizes) and max(sizes) <= 300


@pytest.mark.parametrize(
    "families, message",
    [
        ({"box": {"nx": [2, 3]}}, "families.box is a fixed shape"),
        ({"courtyard": {"nx": [9, 3]}}, "families.courtyard.nx must be an int or [lo, hi] with lo <= hi"),
        ({"courtyard": {"nx": [3, 40]}}, "generator.nx must be <= 16, got 40"),
        ({"spiral": {}}, "generator.type 'spiral' unknown"),
    ],
)
def test_bad_distributions_get_one_line_errors(tmp_path, families, message):
    import yaml

    path = tmp_path / "d.yaml"
    path.write_text(yaml.safe_dump({"name": "d", "families": families}))
    with pytest.raises(StructureError) as err:
        load_distribution(path)
    assert message in str(err.value)
    with pytest.raises(StructureError, match="not found .*shipped: train"):
        load_distribution("nope")


def test_a_distribution_with_fixed_values_always_draws_them():
    dist = StructureDistribution("fixed", {"towers": {"count": (4, 4), "width": (2, 2)}})
    for seed in range(5):
        assert "/count:4/width:2/" in dist.sample(np.random.default_rng(seed))
