"""The lookahead baseline: known optimal assignments on hand-built contexts, the planner at horizon 0,
legality, determinism, comm dropout, and no robot kept waiting for ever."""

import numpy as np
import pytest

from arl.algos.base import DecisionContext, Estimates, decision_context
from arl.algos.baselines.lookahead import LookaheadConfig, LookaheadPolicy
from arl.envs.codes import ActionLayout, BlockState, Status
from arl.envs.config import load_scenario
from arl.envs.core import EnvCore
from arl.evaluation import evaluate
from arl.registry import make_policy

ACT = ActionLayout(2)
O, L, P, C = BlockState.OPEN, BlockState.LOCKED, BlockState.PLACED, BlockState.CARRIED


class StraightLine:
    """A fake estimator: a task takes as many seconds as the metres from the start to its block."""

    def __init__(self, block_xy):
        self.block_xy = np.asarray(block_xy, dtype=float)

    def __call__(self, robots, tasks, start=None):
        eta = np.linalg.norm(np.asarray(start)[:, None, :] - self.block_xy[np.asarray(tasks)][None, :, :], axis=2)
        zeros = np.zeros(eta.shape)
        return Estimates(eta, zeros.astype(int), zeros, np.zeros((*eta.shape, 2)))


def _ro(x, dtype=None):
    a = np.array(x, dtype=dtype)
    a.flags.writeable = False
    return a


def context(robots, blocks, time=0.0, comm_dropout=0.0):
    """A context of robots ``(status, pos, free_in, free_pos, task, offers, battery)`` (offers: the
    blocks offered in the two slots, all valid) and blocks ``(state, support, xy)``, the offers'
    estimates and the estimator those of :class:`StraightLine`."""
    n = len(robots)
    status, pos, free_in, free_pos, task, offers, battery = (list(col) for col in zip(*robots))
    states, support, xy = (list(col) for col in zip(*blocks))
    est = StraightLine(xy)
    offers = np.array([(list(o) + [-1, -1])[:2] for o in offers])
    eta = np.where(offers >= 0, np.linalg.norm(np.array(pos)[:, None] - np.array(xy, dtype=float)[offers], axis=2), 0.0)
    deciding = np.array(status) == Status.IDLE
    mask = np.zeros((n, ACT.n), dtype=bool)
    mask[:, : ACT.k] = offers >= 0
    mask[deciding, ACT.wait] = True
    mask[~deciding] = False
    mask[~deciding, ACT.cont] = True
    return DecisionContext(
        n_robots=n, actions=ACT, time=time, comm_dropout=comm_dropout, observation=_ro(np.zeros((n, 1)), np.float32),
        action_mask=_ro(mask), needs_decision=_ro(deciding), status=_ro(status), pos=_ro(pos, float),
        battery=_ro(battery, float), battery_capacity=_ro([1000.0] * n), offers=_ro(offers), offer_eta=_ro(eta),
        offer_valid=_ro(mask[:, : ACT.k]), block_state=_ro(states), task_queue=_ro(np.flatnonzero(np.array(states) == O)),
        task=_ro(task), payload_limit=_ro([5.0] * n), block_mass=_ro([5.0] * len(blocks)), block_support=_ro(support),
        free_at=_ro(np.array(free_in, dtype=float) + time), free_pos=_ro(free_pos, float), estimate=est,
    )


def act(ctx, **cfg):
    policy = LookaheadPolicy(LookaheadConfig(**cfg))
    policy.reset(0)
    actions = policy.act(ctx)
    assert ctx.action_mask[np.arange(ctx.n_robots), actions].all()
    return actions.tolist()


def idle(pos, offers, battery=900.0):
    return (Status.IDLE, pos, 0.0, pos, -1, offers, battery)


def busy(free_in, free_pos, task=-1, battery=900.0, status=Status.TO_SITE):
    return (status, (50.0, 50.0), free_in, free_pos, task, [], battery)


# block A 10 m east of robot 0, block B 15 m west of it; robot 1 finishes in 1 s next to A
NEAR_A = [idle((0, 0), [0, 1]), busy(1.0, (10, 0))]
TWO_TASKS = [(O, -1, (10, 0)), (O, -1, (-15, 0))]


def test_a_robot_about_to_finish_next_to_a_task_gets_it_and_the_deciding_one_takes_another():
    # robot 0 doing A and robot 1 B costs 10 + (1 + 25) = 36 s; robot 1 A and robot 0 B: (1 + 0) + 15 = 16 s
    assert act(context(NEAR_A, TWO_TASKS)) == [1, ACT.cont]
    assert act(context(NEAR_A, TWO_TASKS), horizon=0.5) == [0, ACT.cont]  # robot 1 is free too late: the planner's choice
    assert act(context([NEAR_A[0], busy(1.0, (10, 0), battery=100.0)], TWO_TASKS)) == [0, ACT.cont]  # it must recharge first


def test_a_deciding_robot_waits_when_its_only_task_goes_to_a_robot_that_finishes_it_sooner():
    only_a = [idle((0, 0), [0]), busy(1.0, (10, 0))]
    assert act(context(only_a, TWO_TASKS[:1])) == [ACT.wait, ACT.cont]  # robot 1: 1 s; robot 0: 10 s
    far = [idle((0, 0), [0]), busy(1.0, (30, 0))]
    assert act(context(far, TWO_TASKS[:1])) == [0, ACT.cont]  # robot 1: 1 + 20 s


def test_a_robot_waits_for_a_locked_task_that_opens_soon_next_to_it():
    # block 0 (1 m away) rests on block 2, which robot 1 places in 5 s; block 1 is open 30 m away;
    # robot 1 will need a recharge, so it plans no task of its own
    blocks = [(L, 2, (1, 0)), (O, -1, (30, 0)), (C, -1, (1, 0))]
    robots = [idle((0, 0), [1]), busy(5.0, (-40, 0), task=2, battery=100.0, status=Status.PLACING)]
    assert act(context(robots, blocks)) == [ACT.wait, ACT.cont]  # 5 + 1 s instead of 30 s
    assert act(context(robots, blocks), horizon=4.0) == [0, ACT.cont]  # it opens beyond the horizon
    # robot 1 will be free: it can take block 1 later (5 + 70 s), so robot 0 does it now and robot 1 block 0
    robots[1] = busy(5.0, (-40, 0), task=2, status=Status.PLACING)
    assert act(context(robots, blocks)) == [0, ACT.cont]  # 30 + (5 + 41) = 76 s beats (5 + 1) + (5 + 70) = 81 s


def test_horizon_zero_is_the_planner_on_hand_built_contexts_and_along_episodes():
    assert act(context(NEAR_A, TWO_TASKS), horizon=0.0) == [0, ACT.cont]
    core = EnvCore(load_scenario("site10x100", faults={"downtime_fraction": 0.1, "comm_dropout": 0.3}))
    planner, lookahead = make_policy("planner"), make_policy("lookahead", {"horizon": 0.0})
    tr = core.reset(5)
    planner.reset(5)
    lookahead.reset(5)
    while not (tr.terminated or tr.truncated):
        ctx = decision_context(core.site, tr)
        actions = planner.act(ctx)
        assert np.array_equal(lookahead.act(ctx), actions), ctx.time
        tr = core.step(actions)
    assert core.site.terminated


def test_a_robot_kept_waiting_takes_its_task_after_max_wait():
    policy = LookaheadPolicy(LookaheadConfig(max_wait=6.0))
    policy.reset(0)
    only_a = [idle((0, 0), [0]), busy(1.0, (10, 0))]  # robot 1 is always about to finish (stalled)
    seen = [policy.act(context(only_a, TWO_TASKS[:1], time=t))[0] for t in (0.0, 2.0, 4.0, 6.0)]
    assert seen == [ACT.wait, ACT.wait, ACT.wait, 0]
    assert policy.stats()["forced"] == 1 and policy.stats()["waits"] == 3


def test_actions_are_legal_under_masks_and_dropout_and_deterministic():
    cfg = load_scenario("site_small", n_robots=5, fleet={"n_heavy": 2}, blocks={"n_types": 2, "heavy_mass": 15.0},
                        site={"depot_supply": "typed"}, faults={"downtime_fraction": 0.2, "comm_dropout": 0.3})
    runs = [evaluate(cfg, "lookahead", lambda: make_policy("lookahead"), 2, seed=4, progress=False).rows for _ in range(2)]
    untimed = [[{k: v for k, v in row.items() if not k.endswith("_ms")} for row in rows] for rows in runs]
    assert untimed[0] == untimed[1]
    assert all(r["invalid_actions"] == 0 and r["success"] for r in runs[0])


def test_it_is_a_single_point_of_failure():
    cfg = load_scenario("site_small", faults={"comm_dropout": 1.0}, episode={"time_limit": 60.0})
    row = evaluate(cfg, "lookahead", lambda: make_policy("lookahead"), 1, seed=0, progress=False).rows[0]
    assert row["blocks_placed"] == 0 and row["policy_replans"] > 0 and row["invalid_actions"] == 0


def test_no_robot_with_a_valid_offer_waits_longer_than_max_wait():
    """The longest run of waits the plan gives one robot that could take a task, in a crowded site."""
    core = EnvCore(load_scenario("site10x100", n_robots=20, site={"depot_supply": "nearest", "n_depots": 2}))
    policy = make_policy("lookahead", {"horizon": 40.0, "max_wait": 6.0})
    wait_time = core.site.cfg.task.wait_time
    tr = core.reset(0)
    policy.reset(0)
    since: dict[int, float] = {}
    longest = 0.0
    while not (tr.terminated or tr.truncated):
        ctx = decision_context(core.site, tr)
        actions = policy.act(ctx)
        could = ctx.needs_decision & ctx.action_mask[:, : ctx.actions.k].any(axis=1)
        for r in range(ctx.n_robots):
            if could[r] and actions[r] == ctx.actions.wait:
                longest = max(longest, ctx.time - since.setdefault(r, ctx.time))
            elif ctx.status[r] != Status.WAITING:
                since.pop(r, None)
        tr = core.step(actions)
    assert core.site.terminated and policy.stats()["waits"] > 0
    assert longest <= 6.0 + wait_time + 1e-6, longest


def test_with_its_suite_parameters_it_keeps_up_with_the_planner_when_robots_outnumber_tasks():
    """50 robots on the 100-block box: more robots than open tasks. With the teams suite's chosen
    parameters lookahead is no more than 5% behind the planner (with the allocation suite's, whose
    robots wait at the structure instead of topping up, it was 40% behind and failed episodes)."""
    from arl.suite import load_suite

    suite = load_suite("teams")
    site = next(s.site for s in suite.scenarios if s.name == "paper_50")
    score = {m: np.mean(evaluate(site, m, lambda m=m: make_policy(m, suite.params[m]), 3, seed=5000,
                                 progress=False).censored_normalized()) for m in ("planner", "lookahead")}
    assert score["lookahead"] <= 1.05 * score["planner"], score
