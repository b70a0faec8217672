import numpy as np
import pytest
import yaml

from arl.envs.structure import StructureError, load_structure, shipped_structures, structure_from_dict


@pytest.mark.parametrize(
    "name,blocks,layers",
    [("box5x5x4", 100, 4), ("pyramid7", 84, 4), ("wall10x3", 30, 3), ("tower2x8", 32, 8), ("small12", 12, 3), ("box10x10x10", 1000, 10)],
)
def test_shipped_structures(name, blocks, layers):
    s = load_structure(name)
    assert s.n_blocks == blocks and s.n_layers == layers
    assert name in shipped_structures()


def test_cells_sorted_by_priority_and_support_graph():
    s = load_structure("small12")
    keys = [(z, y, x) for x, y, z in s.cells.tolist()]
    assert keys == sorted(keys)
    for i, (x, y, z) in enumerate(s.cells.tolist()):
        if z == 0:
            assert s.support[i] == -1
        else:
            assert tuple(s.cells[s.support[i]]) == (x, y, z - 1)


def test_layers_and_generator_agree():
    grid = "\n".join(["###"] * 2)
    a = structure_from_dict({"name": "a", "layers": [grid, grid]})
    b = structure_from_dict({"name": "b", "generator": {"type": "box", "nx": 3, "ny": 2, "nz": 2}})
    assert np.array_equal(a.cells, b.cells)


def test_user_path(tmp_path):
    p = tmp_path / "mine.yaml"
    p.write_text(yaml.safe_dump({"name": "mine", "block": {"size": 0.5, "mass": 4}, "layers": ["##\n#."]}))
    s = load_structure(str(p))
    assert s.n_blocks == 3 and s.block_size == 0.5 and s.block_mass == 4.0


@pytest.mark.parametrize(
    "data,message",
    [
        ({"name": "x", "layers": ["##\n#"]}, "layer 0 row 1 has 1 columns"),
        ({"name": "x", "layers": ["#x"]}, "layer 0 row 0 column 1: unknown character 'x'"),
        ({"name": "x", "layers": ["#.", ".#"]}, "layer 1 row 0 column 1: block has nothing below it"),
        ({"name": "x", "layers": ["..\n.."]}, "empty"),
        ({"layers": ["#"]}, "missing field 'name'"),
        ({"name": 3, "layers": ["#"]}, "field 'name' must be str"),
        ({"name": "x", "block": {"size": "big"}, "layers": ["#"]}, "block.size"),
        ({"name": "x"}, "exactly one of 'layers' or 'generator'"),
        ({"name": "x", "generator": {"type": "dome", "n": 3}}, "generator.type 'dome' unknown"),
        ({"name": "x", "generator": {"type": "box", "nx": 2, "ny": 2}}, "generator.nz missing"),
        ({"name": "x", "generator": {"type": "box", "nx": 2, "ny": 2, "nz": 0}}, "generator.nz must be >= 1"),
        ({"name": "x", "layers": ["#\n#", "#"]}, "layer 1 has 1 rows"),
        ({"name": "x", "colour": "red", "layers": ["#"]}, "unknown field 'colour'"),
    ],
)
def test_malformed_structures_name_file_and_place(tmp_path, data, message):
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(data))
    with pytest.raises(StructureError) as err:
        load_structure(str(p))
    assert str(p) in str(err.value) and message in str(err.value)
    assert "\n" not in str(err.value)


def test_unknown_name_and_bad_yaml(tmp_path):
    with pytest.raises(StructureError, match="not found .*shipped: box10x10x10"):
        load_structure("nope")
    p = tmp_path / "broken.yaml"
    p.write_text("name: [unclosed")
    with pytest.raises(StructureError, match="not valid YAML"):
        load_structure(str(p))
