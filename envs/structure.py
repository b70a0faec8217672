"""Target structures: loading, validation and the task dependency graph (the generator families
are in :mod:`arl.envs.generators`).

A structure is a set of unit cells ``(x, y, z)`` on a grid (``z`` is the layer, 0 = ground).
Every cell is one block and one task. A block needs support: the ground or a placed block
directly below it, so block ``(x, y, z)`` depends on ``(x, y, z - 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..configs import CONFIG_ROOT, shipped
from .generators import SPEC_PREFIX, StructureError, canonical, generate, parse_spec

STRUCTURE_DIR = CONFIG_ROOT / "structure"
BLOCK_CHAR = "#"
EMPTY_CHAR = "."


@dataclass(frozen=True)
class Structure:
    """A validated target structure.

    ``cells`` is an int array of shape (n_blocks, 3) holding ``(x, y, z)`` grid indices, sorted
    by layer then row-major order; the row index is the task id everywhere else.
    """

    name: str
    cells: np.ndarray
    block_size: float = 0.4
    block_mass: float = 5.0
    support: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        index = {tuple(c): i for i, c in enumerate(self.cells.tolist())}
        below = np.array(
            [index.get((x, y, z - 1), -1) if z > 0 else -1 for x, y, z in self.cells.tolist()],
            dtype=np.int64,
        )
        object.__setattr__(self, "support", below)

    @property
    def n_blocks(self) -> int:
        return int(self.cells.shape[0])

    @property
    def n_layers(self) -> int:
        return int(self.cells[:, 2].max()) + 1

    @property
    def footprint(self) -> tuple[int, int]:
        """Grid extent (nx, ny) of the structure's bounding box."""
        return int(self.cells[:, 0].max()) + 1, int(self.cells[:, 1].max()) + 1


def _check_type(value: Any, kind: type | tuple[type, ...], where: str, what: str) -> Any:
    if isinstance(value, bool) or not isinstance(value, kind):
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise StructureError(f"{where}: field '{what}' must be {names}, got {value!r}")
    return value


def _cells_from_layers(layers: Any, where: str) -> list[tuple[int, int, int]]:
    if not isinstance(layers, list) or not layers:
        raise StructureError(f"{where}: field 'layers' must be a non-empty list of ASCII grids")
    cells: list[tuple[int, int, int]] = []
    width: int | None = None
    depth: int | None = None
    for z, layer in enumerate(layers):
        rows = layer.split() if isinstance(layer, str) else layer
        if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
            raise StructureError(f"{where}: layer {z} must be a grid of strings, got {layer!r}")
        depth = len(rows) if depth is None else depth
        if len(rows) != depth:
            raise StructureError(f"{where}: layer {z} has {len(rows)} rows, layer 0 has {depth}")
        for y, row in enumerate(rows):
            width = len(row) if width is None else width
            if len(row) != width:
                raise StructureError(
                    f"{where}: layer {z} row {y} has {len(row)} columns, expected {width} (ragged row)"
                )
            for x, ch in enumerate(row):
                if ch == BLOCK_CHAR:
                    cells.append((x, y, z))
                elif ch != EMPTY_CHAR:
                    raise StructureError(
                        f"{where}: layer {z} row {y} column {x}: unknown character {ch!r} "
                        f"(allowed: '{BLOCK_CHAR}' block, '{EMPTY_CHAR}' empty)"
                    )
    return cells


def _cells_from_generator(gen: Any, where: str) -> list[tuple[int, int, int]]:
    if not isinstance(gen, dict) or "type" not in gen:
        raise StructureError(f"{where}: field 'generator' must be a mapping with a 'type'")
    _, cells = generate(gen["type"], {k: v for k, v in gen.items() if k != "type"}, where)
    return [tuple(c) for c in cells.tolist()]


def structure_from_dict(data: Any, where: str = "<structure>") -> Structure:
    """Validate a parsed structure mapping and build the :class:`Structure`."""
    if not isinstance(data, dict):
        raise StructureError(f"{where}: top level must be a mapping with 'name' and 'layers' or 'generator'")
    unknown = set(data) - {"name", "block", "layers", "generator"}
    if unknown:
        raise StructureError(
            f"{where}: unknown field '{sorted(unknown)[0]}' (allowed: name, block, layers, generator)"
        )
    if "name" not in data:
        raise StructureError(f"{where}: missing field 'name'")
    name = _check_type(data["name"], str, where, "name")
    block = data.get("block", {}) or {}
    if not isinstance(block, dict) or set(block) - {"size", "mass"}:
        raise StructureError(f"{where}: field 'block' must be a mapping with optional 'size' and 'mass'")
    size = float(_check_type(block.get("size", 0.4), (int, float), where, "block.size"))
    mass = float(_check_type(block.get("mass", 5.0), (int, float), where, "block.mass"))
    if size <= 0 or mass <= 0:
        raise StructureError(f"{where}: block.size and block.mass must be > 0, got {size}, {mass}")
    has_layers, has_gen = "layers" in data, "generator" in data
    if has_layers == has_gen:
        raise StructureError(f"{where}: give exactly one of 'layers' or 'generator'")
    cells = _cells_from_layers(data["layers"], where) if has_layers else _cells_from_generator(
        data["generator"], where
    )
    if not cells:
        raise StructureError(f"{where}: the structure is empty (no '{BLOCK_CHAR}' in any layer)")
    present = set(cells)
    for x, y, z in cells:
        if z > 0 and (x, y, z - 1) not in present:
            raise StructureError(
                f"{where}: layer {z} row {y} column {x}: block has nothing below it (no support)"
            )
    ordered = sorted(cells, key=lambda c: (c[2], c[1], c[0]))
    return Structure(name=name, cells=np.array(ordered, dtype=np.int64), block_size=size, block_mass=mass)


def resolve_structure_path(name_or_path: str | Path) -> Path:
    """A shipped structure name (``box5x5x4``) or any path to a YAML file."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    candidate = STRUCTURE_DIR / f"{name_or_path}.yaml"
    if not candidate.exists():
        raise StructureError(
            f"structure {str(name_or_path)!r} not found (shipped: {', '.join(shipped_structures())}; "
            "or give a path to a .yaml file)"
        )
    return candidate


def shipped_structures() -> list[str]:
    """Names of the structures in ``configs/structure/``."""
    return shipped("structure")


def load_structure(name_or_path: str | Path) -> Structure:
    """Load and validate a structure by shipped name, file path or generator spec
    (``gen:FAMILY/NAME:VALUE/...``, :mod:`arl.envs.generators`)."""
    if str(name_or_path).startswith(SPEC_PREFIX):
        family, params = parse_spec(str(name_or_path))
        name = canonical(family, params, f"structure {str(name_or_path)!r}")
        return structure_from_dict({"name": name, "generator": {"type": family, **params}}, where=name)
    path = resolve_structure_path(name_or_path)
    if not path.exists():
        raise StructureError(f"{path}: file not found")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise StructureError(f"{path}: not valid YAML ({exc.__class__.__name__})") from None
    return structure_from_dict(data, where=str(path))
