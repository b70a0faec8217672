import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from arl.envs.config import load_scenario
from arl.envs.layout import build_layout
from arl.envs.structure import load_structure

LAYOUT = build_layout(load_scenario("site10x100"), load_structure("box5x5x4"))
HX, HY = LAYOUT.keepout
HALF = 12.0 - 0.5
coord = st.floats(-HALF, HALF, allow_nan=False)


def outside(x: float, y: float) -> bool:
    return abs(x) >= HX or abs(y) >= HY


def crosses_box(p: np.ndarray, q: np.ndarray) -> bool:
    """Whether segment p-q passes through the keep-out box's interior (dense sampling)."""
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    pts = p + t * (q - p)
    return bool(((np.abs(pts[:, 0]) < HX - 1e-3) & (np.abs(pts[:, 1]) < HY - 1e-3)).any())


@settings(max_examples=200, deadline=None)
@given(coord, coord, coord, coord)
def test_paths_avoid_the_structure_and_path_lengths_match_them(sx, sy, gx, gy):
    start, goal = np.array([sx, sy]), np.array([gx, gy])
    if not outside(gx, gy):
        return  # goals are always outside the keep-out box (poses, depots, chargers)
    route = LAYOUT.path(start.copy(), goal)
    assert np.array_equal(route[-1], goal)
    legs = list(zip([start, *route[:-1]], route))
    assert not any(crosses_box(a, b) for a, b in legs[0 if outside(sx, sy) else 1 :])
    walked = sum(float(np.linalg.norm(b - a)) for a, b in legs)
    assert np.isclose(LAYOUT.path_lengths(start, goal)[0, 0], walked, rtol=1e-12, atol=1e-9)
    assert LAYOUT.path_lengths(start, goal)[0, 0] >= np.linalg.norm(goal - start) - 1e-9


def test_path_lengths_are_a_table_of_single_lookups():
    rng = np.random.default_rng(0)
    starts = rng.uniform(-HALF, HALF, size=(30, 2))
    table = LAYOUT.path_lengths(starts, LAYOUT.depots)
    assert table.shape == (30, len(LAYOUT.depots))
    for i, s in enumerate(starts):
        assert np.array_equal(table[i], LAYOUT.path_lengths(s, LAYOUT.depots)[0])
