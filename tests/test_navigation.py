"""Robots pushed off their routes plan again instead of pressing against the structure (issue 10:
the centralized planner lost to greedy at 20 robots because of it)."""

import numpy as np

from arl.algos.baselines.greedy import GreedyPolicy
from arl.algos.baselines.planner import PlannerPolicy
from arl.envs.codes import Status
from arl.envs.config import load_scenario
from arl.envs.core import EnvCore
from arl.envs.site import Site
from arl.evaluation import run_episode


def test_a_robot_pressed_against_the_fence_plans_around_it():
    """Robot 0 stands against the fence with its next waypoint straight across the structure (as
    after others pushed it past a corner): it reroutes when it stalls and reaches its charger."""
    site = Site(load_scenario("site10x100"))
    site.reset(0)
    st, lay = site.state, site.layout
    fx, _ = lay.fence
    start = np.array([fx + site.cfg.robot.radius - 0.05, 0.0])
    site.bodies[0].position = tuple(start)
    st.pos[0] = start
    site._start_recharge(0)
    across = np.array([-lay.keepout[0], 0.0])
    site.paths[0] = [across, st.goal[0].copy()]
    site._set_waypoint(0)
    assert lay.blocked(st.pos[0], st.waypoint[0], site.cfg.robot.radius)
    act = site.actions
    while site.time < 60.0 and st.status[0] == Status.TO_CHARGER:
        site.step(np.where(st.status == Status.IDLE, act.wait, act.cont))
    assert st.gave_up == 0
    assert st.status[0] in (Status.QUEUE_CHARGER, Status.CHARGING, Status.IDLE)


def test_a_robot_on_a_clear_route_keeps_it():
    site = Site(load_scenario("site10x100"))
    site.reset(0)
    lay = site.layout
    hx, hy = lay.keepout
    assert not lay.blocked(np.array([hx + 1.0, 0.0]), np.array([hx + 1.0, hy + 2.0]), site.cfg.robot.radius)
    assert lay.blocked(np.array([hx + 1.0, 0.0]), np.array([-hx - 1.0, 0.0]), site.cfg.robot.radius)


def test_the_planner_keeps_up_with_greedy_at_20_robots():
    """The episode where a boxed-in robot gave up after 30 s (planner 152.3 s vs greedy 116.3 s
    before the fix): no give-up, and the planner within 5% of greedy."""
    cfg = load_scenario("site10x100", n_robots=20)
    seed = 889089083  # episode 3 of `arl benchmark ... env.n_robots=20 eval.episodes=5 eval.seed=9600`
    planner = run_episode(EnvCore(cfg), PlannerPolicy(), seed)
    greedy = run_episode(EnvCore(cfg), GreedyPolicy(), seed)
    assert planner["gave_up"] == 0
    assert planner["tct"] <= 1.05 * greedy["tct"]
