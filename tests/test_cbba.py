"""CBBA on hand-made contexts with known best assignments, its consensus rules, legality, seeds and dropout."""

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from arl.algos.base import DecisionContext, Estimates, decision_context
from arl.algos.baselines.cbba import CBBAConfig, CBBAPolicy, _Bidder, consensus_round
from arl.envs.codes import ActionLayout, BlockState, Status
from arl.envs.config import ConfigError, load_scenario
from arl.envs.core import EnvCore
from arl.registry import algorithm_config, make_policy


class PlaneEstimator:
    """A TaskEstimator for robots in an empty plane: a task takes the distance from the start to its
    spot plus 1 s, ends at the spot and costs ``energy`` J."""

    def __init__(self, pos, spots, energy=1.0):
        self.pos, self.spots, self.energy = np.asarray(pos, float), np.asarray(spots, float), energy

    def __call__(self, robots, tasks, start=None):
        robots, tasks = np.asarray(robots).reshape(-1), np.asarray(tasks).reshape(-1)
        start = self.pos[robots] if start is None else np.asarray(start, float).reshape(len(robots), 2)
        eta = np.linalg.norm(start[:, None] - self.spots[tasks][None], axis=2) + 1.0
        end = np.broadcast_to(self.spots[tasks], (len(robots), len(tasks), 2))
        return Estimates(eta, np.zeros(eta.shape, dtype=np.int64), np.full(eta.shape, self.energy), end)


def ro(x, dtype=None):
    a = np.array(x, dtype=dtype)
    a.flags.writeable = False
    return a


def context(pos, spots, offers, *, legal=None, deciding=None, k=None, battery=1000.0, dropout=0.0, energy=1.0):
    """A context of robots at ``pos`` and open tasks at ``spots`` (one per block), each robot offered
    the blocks ``offers[r]`` in its first slots (legal where ``legal`` says, by default all)."""
    n, k = len(pos), k or max(len(o) for o in offers)
    act = ActionLayout(k)
    deciding = np.ones(n, bool) if deciding is None else np.asarray(deciding)
    est = PlaneEstimator(pos, spots, energy)
    slots = np.full((n, k), -1)
    mask = np.zeros((n, act.n), dtype=bool)
    for r, blocks in enumerate(offers):
        slots[r, : len(blocks)] = blocks
        mask[r, : len(blocks)] = True if legal is None else legal[r][: len(blocks)]
        mask[r, [act.wait, act.recharge]] = True
    mask[~deciding] = False
    mask[~deciding, act.cont] = True
    slots[~deciding] = -1
    eta = np.where(slots >= 0, est(np.arange(n), np.arange(len(spots))).eta[np.arange(n)[:, None], slots], 0.0)
    return DecisionContext(
        n_robots=n, actions=act, time=0.0, comm_dropout=dropout,
        observation=ro(np.zeros((n, 1)), np.float32), action_mask=ro(mask), needs_decision=ro(deciding),
        status=ro(np.where(deciding, Status.IDLE, Status.TO_DEPOT)), pos=ro(pos, float),
        battery=ro(np.full(n, battery)), battery_capacity=ro(np.full(n, 1000.0)), offers=ro(slots),
        offer_eta=ro(eta), offer_valid=ro(mask[:, :k]), block_state=ro(np.full(len(spots), BlockState.OPEN)),
        task_queue=ro(np.arange(len(spots))), task=ro(np.full(n, -1)), payload_limit=ro(np.full(n, 5.0)),
        block_mass=ro(np.full(len(spots), 5.0)), block_support=ro(np.full(len(spots), -1)),
        free_at=ro(np.where(deciding, 0.0, np.inf)), free_pos=ro(pos, float), estimate=est,
    )


def cbba(ctx, seed=0, **cfg):
    policy = CBBAPolicy(CBBAConfig(**cfg))
    policy.reset(seed)
    return policy.act(ctx), policy


def taken(ctx, actions):
    return [int(ctx.offers[r, a]) if a < ctx.actions.k else None for r, a in enumerate(actions)]


def test_bundle_leaves_a_task_to_the_robot_that_finishes_it_sooner_after_another():
    # robot 0 does A (done at 2 s) then B (at 4 s); robot 1 would finish B only at 9 s
    ctx = context(pos=[[0, 0], [10, 0]], spots=[[1, 0], [2, 0]], offers=[[0, 1], [0, 1]])
    auction = make_policy("auction")
    auction.reset(0)
    assert taken(ctx, auction.act(ctx)) == [0, 1]  # myopic: robot 1 sets out for B
    assert taken(ctx, cbba(ctx, bundle_length=1)[0]) == [0, 1]  # one-task bundles are an auction
    actions, policy = cbba(ctx, bundle_length=2)
    assert taken(ctx, actions) == [0, None] and actions[1] == ctx.actions.wait
    assert policy.stats()["agreed"] == 1.0 and policy.stats()["rounds"] >= 1


def test_consensus_settles_a_clash_greedy_gets_wrong():
    # both are nearest to A; the unique cheapest assignment gives A to robot 1 and B to robot 0
    ctx = context(pos=[[0, 0], [1.5, 0]], spots=[[1, 0], [-2, 0]], offers=[[0, 1], [0, 1]])
    greedy = make_policy("greedy")
    assert taken(ctx, greedy.act(ctx)) == [0, 0]
    for length in (1, 2, 3):
        assert taken(ctx, cbba(ctx, bundle_length=length)[0]) == [1, 0]


@pytest.mark.parametrize("offers", [[[0, 2], [1, 2]], [[0, 2, 1], [1, 2, 0]]])
def test_only_an_offered_legal_task_heads_a_path(offers):
    # block 1 is robot 0's nearest, but not offered to it or not legal: it may only follow block 0
    ctx = context(pos=[[0, 0], [20, 0]], spots=[[3, 0], [0.5, 0], [19, 0]], offers=offers,
                  legal=[[True, True, False], [True, True, True]])
    for length in (1, 2, 3):
        actions, _ = cbba(ctx, bundle_length=length)
        assert taken(ctx, actions) == [0, 2] and ctx.action_mask[np.arange(2), actions].all()


def test_a_robot_with_empty_slots_bundles_only_its_offers():
    # robot 0 offered only A (a free slot: it cannot lift anything else) leaves C to robot 1; with
    # every slot filled it may plan C after A, sooner than robot 1 would do it
    for k, expected in ((2, [0, 2]), (1, [0, None])):
        ctx = context(pos=[[0, 0], [10, 0]], spots=[[1, 0], [9, 0], [2, 0]], offers=[[0], [2]], k=k)
        assert taken(ctx, cbba(ctx, bundle_length=2)[0]) == expected, k


def test_a_bundle_fits_the_battery():
    ctx = context(pos=[[0, 0], [10, 0]], spots=[[1, 0], [2, 0]], offers=[[0, 1], [0, 1]], battery=15.0, energy=10.0)
    assert taken(ctx, cbba(ctx, bundle_length=2, recharge_below=0.0)[0]) == [0, 1]  # robot 0 affords one task


@pytest.mark.parametrize("dropout", [0.0, 0.3])
def test_random_contexts_get_legal_actions_and_without_dropout_no_task_twice(dropout):
    rng = np.random.default_rng(5)
    for case in range(30):
        n, t, k = rng.integers(2, 6), rng.integers(2, 9), 4
        offers = [rng.choice(t, size=min(k, t), replace=False).tolist() for _ in range(n)]
        legal = rng.random((n, min(k, t))) < 0.7
        ctx = context(pos=rng.uniform(0, 10, (n, 2)), spots=rng.uniform(0, 10, (t, 2)), offers=offers, k=k,
                      legal=legal, deciding=rng.random(n) < 0.8, dropout=dropout)
        actions, policy = cbba(ctx, seed=case, bundle_length=int(rng.integers(1, 4)))
        assert ctx.action_mask[np.arange(n), actions].all(), case
        busy = ~ctx.needs_decision
        assert (actions[busy] == ctx.actions.cont).all()
        if dropout == 0.0:
            tasks = [x for x in taken(ctx, actions) if x is not None]
            assert len(tasks) == len(set(tasks)), case
            assert policy.stats()["agreed"] == (1.0 if policy.stats()["auctions"] else 0.0), case


def test_outbid_task_and_the_rest_of_the_bundle_are_dropped():
    me, other = 0, 1
    bidder = _Bidder(legs=None, pool=[0, 1, 2, 3], heads={0}, battery=1.0, cfg=CBBAConfig())
    bidder.bundle, bidder.path = [0, 1, 2], [0, 2, 1]
    y, z = np.array([0.9, 0.7, 0.6, 0.0]), np.array([me, other, me, -1])
    bidder.release(me, y, z)
    assert bidder.bundle == [0] and bidder.path == [0]
    assert z.tolist() == [me, other, -1, -1] and y.tolist() == [0.9, 0.7, 0.0, 0.0]  # the winner's bid stays


def test_consensus_rules_higher_bid_wins_and_stale_claims_are_reset():
    y, z, s = np.array([[0.5, 0.0], [0.7, 0.0]]), np.array([[0, -1], [1, -1]]), np.zeros((2, 2))
    consensus_round(1, np.ones((2, 2), bool), y, z, s)
    assert z.tolist() == [[1, -1], [1, -1]] and y.tolist() == [[0.7, 0.0], [0.7, 0.0]]
    assert s.tolist() == [[0, 1], [1, 0]]
    # robot 1 thinks robot 0 holds task 1 while robot 0 thinks robot 1 does: both drop the claim
    y, z = np.array([[0.0, 0.4], [0.0, 0.4]]), np.array([[-1, 1], [-1, 0]])
    consensus_round(1, np.ones((2, 2), bool), y, z, np.zeros((2, 2)))
    assert z[:, 1].tolist() == [-1, -1]
    # robot 1 says robot 0 holds the task and knows robot 2 later than robot 0: robot 0 drops robot 2's claim
    y, z, s = np.array([[0.3], [0.6], [0.3]]), np.array([[2], [0], [2]]), np.array([[0, 0, 1], [0, 0, 5], [0, 0, 0]])
    heard = np.zeros((3, 3), bool)
    heard[1, 0] = True
    consensus_round(6, heard, y, z, s)
    assert z.ravel().tolist() == [-1, 0, 2] and s[0].tolist() == [0, 6, 5]
    # a lost message changes nothing
    y, z = np.array([[0.5], [0.7]]), np.array([[0], [1]])
    consensus_round(1, np.zeros((2, 2), bool), y, z, np.zeros((2, 2)))
    assert z.tolist() == [[0], [1]]


def test_a_relayed_bid_reaches_a_robot_that_missed_the_winner():
    # robot 2 never hears robot 0 directly; robot 1 relays robot 0's winning bid in the next round
    y, z, s = np.array([[0.9], [0.0], [0.5]]), np.array([[0], [-1], [2]]), np.zeros((3, 3))
    heard = np.ones((3, 3), bool)
    heard[0, 2] = heard[2, 1] = False
    consensus_round(1, heard, y, z, s)
    assert z.ravel().tolist() == [0, 0, 2]
    consensus_round(2, heard, y, z, s)
    assert z.ravel().tolist() == [0, 0, 0]


def _site_context(dropout):
    core = EnvCore(load_scenario("site10x100", faults={"comm_dropout": dropout}))
    return decision_context(core.site, core.reset(4))


def test_the_same_seed_gives_the_same_actions_under_dropout():
    ctx = _site_context(0.5)
    first, policy = cbba(ctx, seed=7)
    again, again_policy = cbba(ctx, seed=7)
    assert np.array_equal(first, again)
    assert policy.stats()["rounds"] == again_policy.stats()["rounds"] > 0


def test_without_messages_every_robot_acts_alone_and_legally():
    ctx = _site_context(1.0)
    actions, policy = cbba(ctx, max_rounds=5)
    assert ctx.action_mask[np.arange(ctx.n_robots), actions].all()
    assert policy.stats()["rounds"] == 5 and policy.stats()["agreed"] == 0.0
    ctx = _site_context(0.0)
    tasks = [x for x in taken(ctx, cbba(ctx)[0]) if x is not None]
    assert len(tasks) == len(set(tasks)) > 1


def test_a_context_without_estimates_is_refused():
    ctx = context(pos=[[0, 0]], spots=[[1, 0]], offers=[[0]])
    with pytest.raises(ValueError, match="estimate"):
        CBBAPolicy().act(dataclasses.replace(ctx, estimate=None))


def test_config_is_validated():
    assert algorithm_config("cbba", {"bundle_length": 5}).bundle_length == 5
    for field, value in (("bundle_length", 0), ("discount", 1.0), ("max_rounds", 0)):
        with pytest.raises(ConfigError, match=f"algo.{field}"):
            algorithm_config("cbba", {field: value})


def test_benchmark_runs_cbba_with_its_parameters_from_the_command_line(tmp_path):
    out = tmp_path / "bench"
    res = subprocess.run([sys.executable, "-m", "arl", "benchmark", "env=site_small", "algos=[auction,cbba]",
                          "algo=cbba", "algo.bundle_length=2", "eval.episodes=1", f"output={out}"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    methods = json.loads((out / "metrics.json").read_text())["methods"]
    assert [m["method"] for m in methods] == ["auction", "cbba"] and methods[1]["sr"] == 100.0
    assert "policy_solve_ms_mean" in methods[1]
    assert "bundle_length: 2" in (out / "config.yaml").read_text()


class RandomLegs:
    """Leg times with no geometry at all (the triangle inequality fails): random, fixed per start."""

    def __init__(self, n_tasks, seed):
        self.n_tasks, self.rng, self.rows = n_tasks, np.random.default_rng(seed), {}

    def row(self, key):
        if key not in self.rows:
            self.rows[key] = (self.rng.uniform(0.1, 30, self.n_tasks).tolist(),
                              self.rng.integers(0, 2, self.n_tasks).tolist(), [0.0] * self.n_tasks)
        return self.rows[key]


def test_bids_along_a_bundle_never_rise_whatever_the_leg_times():
    for seed in range(300):
        bidder = _Bidder(RandomLegs(6, seed), pool=list(range(6)), heads={0, 1, 2}, battery=1.0,
                         cfg=CBBAConfig(bundle_length=5, discount=0.9))
        y, z = np.zeros(6), np.full(6, -1)
        bidder.build(0, y, z)
        bids = y[bidder.bundle]
        assert len(bidder.bundle) > 1 and (np.diff(bids) <= 0).all(), (seed, bids)
