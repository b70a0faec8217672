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


def test_battery_rule_waits_instead_of_recharging_when_nothing_is_offered_if_told():
    from arl.algos.base import BatteryRuleConfig, DecisionContext, default_actions
    from arl.envs.codes import ActionLayout

    act = ActionLayout(2)
    mask = np.zeros((3, act.n), dtype=bool)
    mask[:, [act.wait, act.recharge]] = True  # no valid slot for anyone
    ro = lambda x: np.asarray(x)  # noqa: E731
    ctx = DecisionContext(
        n_robots=3, actions=act, time=0.0, comm_dropout=0.0, observation=ro(np.zeros((3, 1))), action_mask=mask,
        needs_decision=ro([True, True, True]), status=ro([0, 0, 0]), pos=ro(np.zeros((3, 2))),
        battery=ro([900.0, 900.0, 100.0]), battery_capacity=ro([1000.0] * 3),
        offers=ro([[-1, -1], [4, -1], [-1, -1]]),  # robot 1 is offered a task its battery cannot cover
        offer_eta=ro(np.zeros((3, 2))), offer_valid=ro(np.zeros((3, 2), dtype=bool)), block_state=ro([1] * 5),
        task_queue=ro([4]), task=ro([-1] * 3), payload_limit=ro([5.0] * 3), block_mass=ro([5.0] * 5),
        block_support=ro([-1] * 5), free_at=ro([0.0] * 3), free_pos=ro(np.zeros((3, 2))),
    )
    assert default_actions(ctx, BatteryRuleConfig()).tolist() == [act.recharge] * 3
    assert default_actions(ctx, BatteryRuleConfig(recharge_when_idle=False)).tolist() == [act.wait, act.recharge, act.recharge]
