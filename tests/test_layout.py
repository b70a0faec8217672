import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from arl.envs.codes import Status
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


def test_an_errand_ends_at_its_placing_pose_its_charger_or_where_the_robot_is():
    lay = LAYOUT
    status = np.array([[Status.TO_DEPOT, Status.PLACING, Status.TO_CHARGER, Status.CHARGING, Status.IDLE,
                        Status.WAITING, Status.FAILED, Status.TO_SITE]])
    pose = np.array([[3, 5, -1, -1, -1, -1, -1, 7]])
    charger = np.array([[-1, -1, 1, 2, -1, -1, -1, -1]])
    pos = np.arange(16, dtype=float).reshape(1, 8, 2)
    ends = lay.errand_ends(status, pose, charger, pos)
    expected = np.stack([lay.poses[3], lay.poses[5], lay.chargers[1], lay.chargers[2], pos[0, 4], pos[0, 5], pos[0, 6],
                         lay.poses[7]])
    assert ends.shape == (1, 8, 2) and np.array_equal(ends[0], expected)
