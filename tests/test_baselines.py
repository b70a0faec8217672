import numpy as np
import pytest

from arl.algos.base import decision_context
from arl.envs.config import load_scenario
from arl.evaluation import evaluate
from arl.registry import ALGORITHMS, make_policy

BASELINES = sorted(name for name, spec in ALGORITHMS.items() if not spec.learns)


@pytest.mark.parametrize("name", BASELINES)
def test_every_baseline_completes_site_small(name):
    result = evaluate(load_scenario("site_small"), name, lambda: make_policy(name), episodes=3, seed=11, progress=False)
    assert all(r["success"] for r in result.rows), [r["blocks_placed"] for r in result.rows]
    assert all(r["invalid_actions"] == 0 for r in result.rows)


@pytest.mark.parametrize("name", BASELINES)
def test_actions_are_legal_under_faults(name):
    from arl.envs.core import EnvCore

    core = EnvCore(load_scenario("site_small", faults={"downtime_fraction": 0.3, "comm_dropout": 0.5}))
    policy = make_policy(name)
    for seed in range(3):
        tr = core.reset(seed)
        policy.reset(seed)
        while not (tr.terminated or tr.truncated):
            actions = policy.act(decision_context(core.site, tr))
            assert tr.action_mask[np.arange(core.site.n), actions].all()
            tr = core.step(actions)


def test_planner_beats_ptq_beats_random_on_site10x100():
    cfg = load_scenario("site10x100")
    tct = {
        name: np.mean([r["tct"] for r in evaluate(cfg, name, lambda n=name: make_policy(n), 6, seed=0, progress=False).rows])
        for name in ("planner", "ptq", "random")
    }
    assert tct["planner"] < tct["ptq"] < tct["random"], tct


def test_planner_is_a_single_point_of_failure():
    cfg = load_scenario("site_small", faults={"comm_dropout": 1.0}, episode={"time_limit": 60.0})
    planner = evaluate(cfg, "planner", lambda: make_policy("planner"), 1, seed=0, progress=False).rows[0]
    greedy = evaluate(cfg, "greedy", lambda: make_policy("greedy"), 1, seed=0, progress=False).rows[0]
    assert planner["blocks_placed"] == 0 and planner["policy_replans"] > 0
    assert greedy["blocks_placed"] > 0


def test_ptq_takes_tasks_in_priority_order():
    from arl.envs.core import EnvCore

    core = EnvCore(load_scenario("site10x100"))
    tr = core.reset(0)
    policy = make_policy("ptq")
    actions = policy.act(decision_context(core.site, tr))
    taken = sorted(int(core.site.state.offers[r, a]) for r, a in enumerate(actions) if a < core.site.k)
    assert taken == list(range(len(taken))), taken
