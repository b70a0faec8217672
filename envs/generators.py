"""Generator families of target structures: the fixed shapes and the seeded, procedural ones.

Every family builds a **height map** ``H`` (``(nx, ny)`` ints; column ``(x, y)`` holds the blocks
``z < H[x, y]``), so every block stands on the ground or on the block below it. The seeded families
also leave empty every column deeper than ``MAX_DEPTH`` cells inside the footprint's bounding box:
placing poses stand outside that box, and with the default robot (reach 2.1 m, radius 0.3 m,
clearance 0.35 m) and 0.4 m blocks a column up to 3 cells in from the box's edge is within reach.
So a generated structure is valid and buildable on any site that holds its footprint
(``tests/test_generators.py`` checks both for every family, over many seeds and sizes).

A family is named with its parameters in config in two ways:

- a structure YAML: ``generator: {type: courtyard, seed: 3, nx: 10}``;
- a spec string, e.g. ``env.structure=gen:courtyard/seed:3/nx:10``. It reads ``gen:FAMILY`` and then
  ``/NAME:VALUE`` per parameter: Hydra's override grammar allows no ``=`` in a value.

Parameters left out take their defaults, and ``seed`` defaults to 0. A :class:`StructureDistribution`
samples a family, its parameters and a seed, for training over many structures.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
import yaml

from ..configs import config_file, shipped

SPEC_PREFIX = "gen:"
MAX_DEPTH = 3  # deepest column (cells in from the footprint's edge) a seeded family keeps


class StructureError(ValueError):
    """A structure file, generator call or structure distribution is malformed; the message names
    the file (or spec) and the field."""


@dataclass(frozen=True)
class Param:
    """An integer parameter of a family: default and inclusive range."""

    name: str
    default: int
    lo: int
    hi: int
    doc: str


@dataclass(frozen=True)
class Family:
    """A generator family: ``heights(rng, **params)`` returns the (nx, ny) height map; ``rng`` is
    ``None`` for the fixed shapes (they take no seed)."""

    name: str
    heights: Callable[..., np.ndarray]
    params: tuple[Param, ...]
    seeded: bool
    doc: str


# ---------------------------------------------------------------------- fixed shapes
def _box(_rng: None, nx: int, ny: int, nz: int) -> np.ndarray:
    return np.full((nx, ny), nz)


def _pyramid(_rng: None, base: int) -> np.ndarray:
    edge = np.minimum(np.arange(base), base - 1 - np.arange(base))  # cells in from the nearer edge
    return np.minimum(edge[:, None], edge[None, :]) + 1


def _wall(_rng: None, length: int, height: int) -> np.ndarray:
    return np.full((length, 1), height)


def _tower(_rng: None, width: int, height: int) -> np.ndarray:
    return np.full((width, width), height)


# ---------------------------------------------------------------------- seeded families
def _courtyard(rng: np.random.Generator, nx: int, ny: int, thickness: int, height: int, gates: int) -> np.ndarray:
    """A ring of walls ``thickness`` deep around an empty yard; each side's height is drawn in
    ``[1, height]``; ``gates`` one-cell openings cut through the walls at random places."""
    h = np.zeros((nx, ny), dtype=np.int64)
    t = min(thickness, (min(nx, ny) - 1) // 2)
    sides = rng.integers(1, height + 1, size=4)
    h[:, :t] = sides[0]
    h[:, ny - t :] = sides[1]
    h[:t, t : ny - t] = sides[2]
    h[nx - t :, t : ny - t] = sides[3]
    walls = ((slice(0, t), slice(ny - t, ny)), (slice(0, t), slice(nx - t, nx)))  # (y of sides 0, 1), (x of sides 2, 3)
    for _ in range(gates):
        side = int(rng.integers(4))
        if side < 2:
            h[int(rng.integers(t, nx - t)), walls[0][side]] = 0
        else:
            h[walls[1][side - 2], int(rng.integers(t, ny - t))] = 0
    return h


def _arms(rng: np.random.Generator, length: int, width: int, height: int, n_arms: int) -> np.ndarray:
    """An L (two arms) or a U (three): a base arm ``length`` long and ``width`` deep, and arms of
    random lengths rising from its ends; every arm's height is drawn in ``[1, height]``."""
    legs = rng.integers(width + 1, max(length, width + 1) + 1, size=2)
    ny = int(legs.max()) if n_arms == 3 else int(legs[0])
    h = np.zeros((length, ny), dtype=np.int64)
    heights = rng.integers(1, height + 1, size=n_arms)
    h[:, :width] = heights[0]
    h[:width, width : legs[0]] = heights[1]
    if n_arms == 3:
        h[length - width :, width : legs[1]] = heights[2]
    return h


def _l_shape(rng: np.random.Generator, length: int, width: int, height: int) -> np.ndarray:
    """An L of two arms (see :func:`_arms`)."""
    return _arms(rng, length, width, height, 2)


def _u_shape(rng: np.random.Generator, length: int, width: int, height: int) -> np.ndarray:
    """A U of three arms (see :func:`_arms`)."""
    return _arms(rng, length, width, height, 3)


def _buildings(rng: np.random.Generator, count: int, size: int, height: int, spacing: int) -> np.ndarray:
    """``count`` separate box buildings in a row, each with sides drawn in ``[2, size]`` and a
    height in ``[1, height]``, ``spacing`` empty cells apart, each shifted sideways at random."""
    dims = rng.integers(2, size + 1, size=(count, 2))
    tall = rng.integers(1, height + 1, size=count)
    ny = int(dims[:, 1].max())
    h = np.zeros((int(dims[:, 0].sum()) + spacing * (count - 1), ny), dtype=np.int64)
    x = 0
    for (w, d), z in zip(dims.tolist(), tall.tolist()):
        y = int(rng.integers(0, ny - d + 1))
        h[x : x + w, y : y + d] = z
        x += w + spacing
    return h


def _terrace(rng: np.random.Generator, nx: int, ny: int, height: int) -> np.ndarray:
    """Terraces (stairs) falling from ``height`` one layer per step along x, each step at least one
    column wide and the spare columns shared out among them at random."""
    steps = min(height, nx)
    widths = 1 + rng.multinomial(nx - steps, np.full(steps, 1 / steps))
    levels = np.repeat(height - np.arange(steps), widths)
    return np.repeat(levels[:, None], ny, axis=1)


def _towers(rng: np.random.Generator, count: int, width: int, height: int, spacing: int) -> np.ndarray:
    """A grid of ``count`` towers, ``width`` x ``width`` each and ``spacing`` cells apart, of
    heights drawn in ``[1, height]``."""
    cols = int(np.ceil(np.sqrt(count)))
    rows = int(np.ceil(count / cols))
    pitch = width + spacing
    h = np.zeros((cols * pitch - spacing, rows * pitch - spacing), dtype=np.int64)
    for i, z in enumerate(rng.integers(1, height + 1, size=count).tolist()):
        x, y = (i % cols) * pitch, (i // cols) * pitch
        h[x : x + width, y : y + width] = z
    return h


def _heightmap(rng: np.random.Generator, nx: int, ny: int, height: int, smooth: int) -> np.ndarray:
    """Random column heights in ``[0, height]``, averaged over ``(2 smooth + 1)^2`` neighbourhoods
    (a rough terrain of mounds and pits); at least one block."""
    raw = rng.uniform(0, height + 1, size=(nx, ny))
    pad = np.pad(raw, smooth, mode="edge")
    k = 2 * smooth + 1
    window = np.lib.stride_tricks.sliding_window_view(pad, (k, k)).mean(axis=(-1, -2))
    h = np.clip(np.floor(window), 0, height).astype(np.int64)
    if not h.any():
        h[nx // 2, ny // 2] = 1
    return h


def _p(name: str, default: int, lo: int, hi: int, doc: str) -> Param:
    return Param(name, default, lo, hi, doc)


SIDE, TALL = 16, 8  # the seeded families' largest side (cells) and height (layers)
FIXED = 1000  # the fixed shapes' largest parameter
FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("box", _box, (_p("nx", 5, 1, FIXED, "cells along x"), _p("ny", 5, 1, FIXED, "cells along y"),
                         _p("nz", 4, 1, FIXED, "layers")), False, "a solid box"),
    Family("pyramid", _pyramid, (_p("base", 7, 1, FIXED, "side of the bottom layer"),), False,
           "a stepped pyramid, each layer one cell in from the one below"),
    Family("wall", _wall, (_p("length", 10, 1, FIXED, "cells"), _p("height", 3, 1, FIXED, "layers")), False, "a straight wall"),
    Family("tower", _tower, (_p("width", 2, 1, FIXED, "side (cells)"), _p("height", 8, 1, FIXED, "layers")), False,
           "a square tower"),
    Family("courtyard", _courtyard, (_p("nx", 10, 3, SIDE, "outer side along x"), _p("ny", 10, 3, SIDE, "outer side along y"),
                                     _p("thickness", 2, 1, 3, "wall depth (cells)"), _p("height", 3, 1, TALL, "tallest side"),
                                     _p("gates", 2, 0, 4, "openings in the ring")), True,
           "a ring of walls of varied heights around an empty yard, with gates"),
    Family("l_shape", _l_shape, (_p("length", 10, 3, SIDE, "base arm length"), _p("width", 2, 1, 3, "arm depth"),
                                 _p("height", 4, 1, TALL, "tallest arm")), True, "an L of two arms of varied lengths and heights"),
    Family("u_shape", _u_shape, (_p("length", 10, 3, SIDE, "base arm length"), _p("width", 2, 1, 3, "arm depth"),
                                 _p("height", 4, 1, TALL, "tallest arm")), True, "a U of three arms of varied lengths and heights"),
    Family("buildings", _buildings, (_p("count", 3, 1, 5, "buildings"), _p("size", 4, 2, 6, "largest side (cells)"),
                                     _p("height", 5, 1, TALL, "tallest building"), _p("spacing", 2, 1, 4, "gap (cells)")),
           True, "separate box buildings of varied sizes and heights in a row"),
    Family("terrace", _terrace, (_p("nx", 8, 1, SIDE, "cells along the fall"), _p("ny", 4, 1, 7, "cells across"),
                                 _p("height", 4, 1, TALL, "top step")), True, "stairs falling in steps of random widths"),
    Family("towers", _towers, (_p("count", 6, 1, 9, "towers"), _p("width", 2, 1, 2, "tower side (cells)"),
                               _p("height", 6, 1, TALL, "tallest tower"), _p("spacing", 1, 1, 3, "gap (cells)")),
           True, "a grid of towers of varied heights"),
    Family("heightmap", _heightmap, (_p("nx", 7, 1, SIDE, "cells along x"), _p("ny", 7, 1, SIDE, "cells along y"),
                                     _p("height", 5, 1, TALL, "tallest column"), _p("smooth", 1, 0, 3, "smoothing radius")),
           True, "a random supported height map (mounds and pits)"),
)}


def _family(name: Any, where: str) -> Family:
    if name not in FAMILIES:
        raise StructureError(f"{where}: generator.type {name!r} unknown (allowed: {', '.join(sorted(FAMILIES))})")
    return FAMILIES[name]


def _check(family: Family, params: Mapping[str, Any], where: str) -> dict[str, int]:
    """``params`` of ``family`` completed with defaults, each checked against its range."""
    allowed = [p.name for p in family.params] + (["seed"] if family.seeded else [])
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise StructureError(f"{where}: generator.{unknown[0]} is not a parameter of {family.name!r} "
                             f"(allowed: {', '.join(allowed)})")
    out = {}
    for p in family.params:
        if p.name not in params and not family.seeded:
            raise StructureError(f"{where}: generator.{p.name} missing for {family.name!r}")
        value = params.get(p.name, p.default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise StructureError(f"{where}: field 'generator.{p.name}' must be int, got {value!r}")
        if value < p.lo:
            raise StructureError(f"{where}: generator.{p.name} must be >= {p.lo}, got {value}")
        if value > p.hi:
            raise StructureError(f"{where}: generator.{p.name} must be <= {p.hi}, got {value}")
        out[p.name] = value
    if family.seeded:
        seed = params.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise StructureError(f"{where}: generator.seed must be an int >= 0, got {seed!r}")
        out["seed"] = seed
    return out


def _carve(h: np.ndarray) -> np.ndarray:
    """``h`` with every column deeper than ``MAX_DEPTH`` cells inside the bounding box of its
    non-empty columns emptied (out of the placing arm's reach)."""
    xs, ys = np.nonzero(h)
    x0, x1, y0, y1 = xs.min(), xs.max(), ys.min(), ys.max()
    x, y = np.arange(h.shape[0])[:, None], np.arange(h.shape[1])[None, :]
    depth = np.minimum(np.minimum(x - x0, x1 - x), np.minimum(y - y0, y1 - y))
    return np.where(depth > MAX_DEPTH, 0, h)


def canonical(name: Any, params: Mapping[str, Any], where: str = "<generator>") -> str:
    """The spec string of family ``name`` with ``params`` completed by their defaults (checked)."""
    return spec(name, _check(_family(name, where), params, where))


def generate(name: Any, params: Mapping[str, Any], where: str = "<generator>") -> tuple[str, np.ndarray]:
    """(canonical spec name, (n, 3) cells ``(x, y, z)``) of family ``name`` with ``params``."""
    family = _family(name, where)
    args = _check(family, params, where)
    seed = args.pop("seed", None)
    h = family.heights(np.random.default_rng(seed) if family.seeded else None, **args)
    if family.seeded:
        h = _carve(h)
        args["seed"] = seed
    xs, ys = np.nonzero(h)
    h = h[xs.min() : xs.max() + 1, ys.min() : ys.max() + 1]  # the grid starts at the footprint
    cells = np.array([(x, y, z) for z in range(int(h.max())) for y in range(h.shape[1]) for x in range(h.shape[0])
                      if h[x, y] > z], dtype=np.int64)
    return spec(family.name, args), cells


def spec(name: str, params: Mapping[str, int]) -> str:
    """The spec string of family ``name`` with ``params`` (every parameter, in declared order)."""
    return SPEC_PREFIX + name + "".join(f"/{k}:{v}" for k, v in params.items())


def parse_spec(text: str) -> tuple[str, dict[str, int]]:
    """``gen:FAMILY/NAME:VALUE/...`` -> (family name, parameters given)."""
    family, *parts = text[len(SPEC_PREFIX):].split("/")
    params: dict[str, int] = {}
    for part in parts:
        key, sep, value = part.partition(":")
        if not sep or not key or not value.lstrip("-").isdigit():
            raise StructureError(f"structure {text!r}: {part!r} is not NAME:INTEGER (write gen:FAMILY/NAME:VALUE/...)")
        params[key] = int(value)
    return family, params


@dataclass(frozen=True)
class StructureDistribution:
    """A distribution over generated structures: a family drawn uniformly from ``families``, each
    of its parameters uniformly from its ``[lo, hi]`` (or fixed), and a seed."""

    name: str
    families: Mapping[str, Mapping[str, tuple[int, int]]]

    def sample(self, rng: np.random.Generator, seeds: tuple[int, int] = (0, 2**31)) -> str:
        """A spec string drawn from the distribution, its seed from ``[seeds[0], seeds[1])``."""
        names = sorted(self.families)
        name = names[int(rng.integers(len(names)))]
        params = {k: int(rng.integers(lo, hi + 1)) for k, (lo, hi) in self.families[name].items()}
        params["seed"] = int(rng.integers(*seeds))
        return spec(name, _check(FAMILIES[name], params, f"distribution {self.name!r}"))


def distribution_from_dict(data: Any, where: str) -> StructureDistribution:
    """Validate ``{name, families: {FAMILY: {PARAM: [lo, hi] | value}}}`` and build the distribution."""
    if not isinstance(data, Mapping) or set(data) != {"name", "families"}:
        raise StructureError(f"{where}: must be a mapping with exactly 'name' and 'families'")
    if not isinstance(data["families"], Mapping) or not data["families"]:
        raise StructureError(f"{where}: field 'families' must be a non-empty mapping of family -> parameter ranges")
    families: dict[str, dict[str, tuple[int, int]]] = {}
    for name, ranges in data["families"].items():
        family = _family(name, f"{where}: families")
        if not family.seeded:
            raise StructureError(f"{where}: families.{name} is a fixed shape; a distribution needs seeded families "
                                 f"(allowed: {', '.join(sorted(n for n, f in FAMILIES.items() if f.seeded))})")
        out = {}
        for key, value in (ranges or {}).items():
            lo, hi = (value, value) if isinstance(value, int) and not isinstance(value, bool) else tuple(value) if (
                isinstance(value, list) and len(value) == 2) else (None, None)
            if not all(isinstance(v, int) and not isinstance(v, bool) for v in (lo, hi)) or lo > hi:
                raise StructureError(f"{where}: families.{name}.{key} must be an int or [lo, hi] with lo <= hi, got {value!r}")
            _check(family, {key: lo}, f"{where}: families.{name}")
            _check(family, {key: hi}, f"{where}: families.{name}")
            out[key] = (lo, hi)
        families[name] = out
    return StructureDistribution(str(data["name"]), families)


def load_distribution(name_or_path: str | Path) -> StructureDistribution:
    """A shipped distribution (``configs/structure_distribution/NAME.yaml``) or a YAML path."""
    path = config_file(name_or_path, "structure_distribution")
    if not path.exists():
        names = ", ".join(shipped("structure_distribution"))
        raise StructureError(f"structure distribution {str(name_or_path)!r} not found (shipped: {names})")
    return distribution_from_dict(yaml.safe_load(path.read_text()), str(path))
