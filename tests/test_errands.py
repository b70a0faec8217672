"""When and where each robot is next free (algos/errands.py, the context's free_at / free_pos)."""

import numpy as np
import pytest

from arl.algos.base import decision_context
from arl.algos.errands import leg_time
from arl.envs.codes import DOWN, STATUS_NAMES, Status
from arl.envs.config import load_scenario
from arl.envs.core import EnvCore
from arl.registry import make_policy


def test_a_leg_from_rest_to_its_end_costs_what_the_env_estimates():
    # the offers' estimate counts a leg as d / v plus v / (2a) accelerating and v / (2a) braking
    t = leg_time(np.array([10.0]), 0.0, np.array([1.5]), np.array([1.0]), np.array([0.0]))
    assert t == pytest.approx(10.0 / 1.5 + 1.5 / 1.0)
    at_speed = leg_time(np.array([10.0]), 1.5, np.array([1.5]), np.array([1.0]), np.array([1.5]))
    assert at_speed == pytest.approx(8.5 / 1.5)  # no braking: it counts as arrived before it would brake


def _predictions(scenario: str, seeds: range, **overrides):
    """(status, predicted free time, time of the prediction, observed free time) of every busy,
    up robot at every decision epoch of greedy episodes; the contexts seen on the way are checked."""
    core = EnvCore(load_scenario(scenario, **overrides))
    policy = make_policy("greedy")
    out = []
    for seed in seeds:
        tr = core.reset(seed)
        policy.reset(seed)
        pending: dict[int, list] = {}
        while not (tr.terminated or tr.truncated):
            ctx = decision_context(core.site, tr)
            idle = ctx.status == Status.IDLE
            assert (ctx.free_at[idle] == ctx.time).all() and np.array_equal(ctx.free_pos[idle], ctx.pos[idle])
            assert np.isinf(ctx.free_at[DOWN[ctx.status]]).all() and (ctx.free_at[~DOWN[ctx.status]] >= ctx.time).all()
            for r in range(ctx.n_robots):
                if idle[r]:
                    out += [(s, pred, t, ctx.time) for s, pred, t in pending.pop(r, [])]
                elif not DOWN[ctx.status[r]]:
                    pending.setdefault(r, []).append((int(ctx.status[r]), float(ctx.free_at[r]), ctx.time))
                else:
                    pending.pop(r, None)  # a robot that went down is free again only when repaired
            tr = core.step(policy.act(ctx))
    return out


@pytest.mark.parametrize("overrides", [{}, {"robot": {"battery_capacity": 2500.0}, "n_robots": 4}], ids=["tasks", "charging"])
def test_busy_robots_are_free_again_about_when_estimated(overrides):
    rows = _predictions("site_small", range(3), **overrides)
    seen = {STATUS_NAMES[s] for s, *_ in rows}
    assert {"to_depot", "picking", "to_site", "placing"} <= seen
    if overrides:
        assert {"to_charger", "charging"} <= seen
    for status, pred, t, actual in rows:
        remaining = actual - t
        assert abs(actual - pred) <= 0.5 + 0.2 * remaining, (STATUS_NAMES[status], pred, t, actual)
    errors = np.array([actual - pred for _, pred, _, actual in rows])
    assert abs(np.median(errors)) < 0.3


def test_down_robots_are_never_free_and_busy_ones_end_at_their_pose_or_charger():
    core = EnvCore(load_scenario("site_small", faults={"downtime_fraction": 0.3, "permanent_fraction": 0.34}))
    policy = make_policy("greedy")
    tr = core.reset(3)
    policy.reset(3)
    seen_down = False
    lay = core.site.layout
    while not (tr.terminated or tr.truncated):
        ctx = decision_context(core.site, tr)
        st = core.site.state
        down = DOWN[ctx.status]
        seen_down |= down.any()
        assert np.isinf(ctx.free_at[down]).all()
        on_task = st.pose >= 0
        assert np.array_equal(ctx.free_pos[on_task], lay.poses[st.pose[on_task]])
        charging = st.charger >= 0
        assert np.array_equal(ctx.free_pos[charging], lay.chargers[st.charger[charging]])
        tr = core.step(policy.act(ctx))
    assert seen_down
