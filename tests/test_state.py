"""The declared site state, its parameters, the shared scenario, and the read-only decision context."""

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import arl.envs
from arl.algos.base import DecisionContext, Estimates, decision_context
from arl.envs.codes import ActionLayout, BlockState, Status
from arl.envs.config import load_scenario
from arl.envs.core import BatchCore, EnvCore
from arl.envs.offers import task_estimates
from arl.envs.site import Site
from arl.envs.state import STATE_FIELDS, SiteState
from arl.registry import ALGORITHMS, make_policy

from conftest import run_random

BASELINES = sorted(name for name, spec in ALGORITHMS.items() if not spec.learns)
FAULTS = {"downtime_fraction": 0.2, "permanent_fraction": 0.34, "comm_dropout": 0.3}


# ---------------------------------------------------------------------- declared state
def test_every_field_is_declared_with_unit_and_meaning():
    assert [f.name for f in STATE_FIELDS] == [f.name for f in dataclasses.fields(SiteState)]
    for f in STATE_FIELDS:
        assert f.dtype in (np.float64, np.int64, np.bool_), f.name
        assert f.spec.unit and f.spec.doc, f.name


def test_store_arrays_have_the_declared_shapes_and_nothing_else():
    core = BatchCore(load_scenario("site_small"), n_sites=3)
    store, dims = core.store, core.store.scenario.dims
    assert set(vars(store)) == {"scenario", "n_sites", "worlds"}  # every array is a declared field
    for f in STATE_FIELDS:
        arr = getattr(store, f.name)
        assert arr.shape == (3, *dims.shape(f.spec.axes)) and arr.dtype == f.dtype, f.name
    with pytest.raises(dataclasses.FrozenInstanceError):
        store.battery = np.zeros_like(store.battery)  # write in place, never rebind
    with pytest.raises(dataclasses.FrozenInstanceError):
        core.sites[0].state.battery = np.zeros(3)


def test_site_keeps_no_undeclared_arrays():
    site = Site(load_scenario("site_small", faults=FAULTS))
    run_random(site, seed=1)
    arrays = {k for k, v in vars(site).items() if isinstance(v, np.ndarray)}
    assert arrays <= {"_energy0"}, arrays  # only the current step's starting energy


def test_scenario_is_built_once_and_shared_by_the_batch():
    core = BatchCore(load_scenario("site_small"), n_sites=3)
    scenario = core.store.scenario
    assert all(site.scenario is scenario and site.layout is scenario.layout for site in core.sites)
    assert not any(hasattr(site, name) for site in core.sites for name in ("neighbours", "above", "lift_energy"))
    supported = scenario.structure.support >= 0
    assert (scenario.above[scenario.structure.support[supported]] == np.flatnonzero(supported)).all()


def _envs_imports(module: str) -> set[str]:
    """The ``arl.envs`` modules that ``module`` imports, directly or through others (any import
    statement, ``TYPE_CHECKING`` blocks included)."""
    root = Path(arl.envs.__file__).parent
    seen: set[str] = set()
    todo = [module]
    while todo:
        tree = ast.parse((root / f"{todo.pop()}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                names = [node.module] if node.module else [a.name for a in node.names]
                for name in names:
                    if name not in seen:
                        seen.add(name)
                        todo.append(name)
    return seen


@pytest.mark.parametrize("module", ["store", "physics", "offers", "masks", "scenario", "observation"])
def test_the_store_and_its_passes_do_not_import_the_site(module):
    assert "site" not in _envs_imports(module)
    assert "state" in _envs_imports(module)  # the check sees through the imports


# ---------------------------------------------------------------------- parameters
def test_parameters_default_to_the_config_and_survive_resets():
    cfg = load_scenario("site_small")
    core = BatchCore(cfg, n_sites=2)
    store, structure = core.store, core.store.scenario.structure
    expected = {
        "max_speed": cfg.robot.max_speed, "max_accel": cfg.robot.max_accel, "battery_capacity": cfg.robot.battery_capacity,
        "payload_limit": structure.block_mass, "drive_efficiency": cfg.energy.drive_efficiency, "empty_mass": cfg.robot.mass,
        "block_type": 0, "block_mass": structure.block_mass,
    }
    for name, value in expected.items():
        assert (getattr(store, name) == value).all(), name
    centre = core.store.scenario.layout.block_height - structure.block_size / 2
    lift = structure.block_mass * cfg.energy.gravity * centre / cfg.energy.lift_efficiency
    assert np.array_equal(store.lift_energy, np.broadcast_to(lift, store.lift_energy.shape))
    store.max_speed[1] = 0.7
    core.reset([0, 1], [0, 0])
    assert (store.max_speed[1] == 0.7).all() and (store.max_speed[0] == cfg.robot.max_speed).all()
    assert (store.battery == store.battery_capacity).all() and (store.mass == store.empty_mass).all()


def test_robot_parameters_are_what_offers_and_physics_use():
    core = BatchCore(load_scenario("site_small"), n_sites=2)
    store = core.store
    store.max_speed[1] *= 0.5
    store.payload_limit[1, 0] = 0.5 * store.block_mass[1, 0]
    tr = core.reset([0, 1], [4, 4])
    n = store.scenario.n_robots
    tasks = np.flatnonzero(store.block_state[0] == BlockState.OPEN)
    fast, _, _ = task_estimates(store, np.zeros(n, dtype=np.int64), np.arange(n), tasks)
    slow, _, _ = task_estimates(store, np.ones(n, dtype=np.int64), np.arange(n), tasks)
    assert (slow > fast).all()
    assert (store.offers[1, 0] == -1).all() and not tr.action_mask[1, 0, : store.scenario.actions.k].any()
    top = np.zeros(2)
    rng = np.random.default_rng(0)
    for _ in range(40):
        tr = core.step([0, 1], np.where(tr.action_mask, rng.random(tr.action_mask.shape), -1).argmax(-1))
        top = np.maximum(top, np.linalg.norm(store.vel, axis=-1).max(axis=1))
    assert top[1] <= 0.5 * 1.5 * 1.05 < top[0]


# ---------------------------------------------------------------------- decision context
def _context(seed: int = 2):
    core = EnvCore(load_scenario("site_small", faults=FAULTS))
    tr = core.reset(seed)
    return core, tr, decision_context(core.site, tr)


def test_context_arrays_are_read_only_and_the_context_frozen():
    _, _, ctx = _context()
    arrays = [f.name for f in dataclasses.fields(ctx) if isinstance(getattr(ctx, f.name), np.ndarray)]
    assert len(arrays) >= 10
    for name in arrays:
        arr = getattr(ctx, name)
        with pytest.raises(ValueError, match="read-only"):
            arr[...] = arr
    with pytest.raises(dataclasses.FrozenInstanceError):
        ctx.offers = np.zeros_like(ctx.offers)
    assert not hasattr(ctx, "site")


def test_context_matches_the_site_and_is_a_snapshot():
    core, tr, ctx = _context()
    site, st = core.site, core.site.state
    for f in dataclasses.fields(ctx):
        if f.name in {f.name for f in STATE_FIELDS}:
            assert np.array_equal(getattr(ctx, f.name), getattr(st, f.name)), f.name
            assert not np.shares_memory(getattr(ctx, f.name), getattr(st, f.name)), f.name
    assert np.array_equal(ctx.observation, tr.observation) and np.array_equal(ctx.action_mask, st.mask)
    assert np.array_equal(ctx.needs_decision, site.needs_decision) and ctx.time == site.time
    assert np.array_equal(ctx.task_queue, np.flatnonzero(st.block_state == BlockState.OPEN))
    assert ctx.n_robots == site.n and ctx.actions == site.actions and ctx.comm_dropout == FAULTS["comm_dropout"]
    offers = ctx.offers.copy()
    core.step(np.where(ctx.action_mask, np.arange(ctx.actions.n)[::-1], -1).argmax(1))
    assert np.array_equal(ctx.offers, offers)


def test_context_estimator_gives_the_offers_figures_from_any_start_and_is_a_snapshot():
    core, _, ctx = _context()
    robots, slots = np.nonzero(ctx.offers >= 0)
    est = ctx.estimate(robots, np.unique(ctx.offers[robots, slots]))
    cols = np.searchsorted(np.unique(ctx.offers[robots, slots]), ctx.offers[robots, slots])
    assert np.allclose(est.eta[np.arange(len(robots)), cols], ctx.offer_eta[robots, slots])
    lay = core.site.layout
    assert np.allclose(est.end, lay.poses[lay.best_pose[est.depot, np.unique(ctx.offers[robots, slots])[None, :]]])
    tasks = ctx.task_queue[:3]
    here = ctx.estimate([0], tasks)
    far = ctx.estimate([0], tasks, start=ctx.pos[[0]] + [[30.0, 30.0]])
    assert (far.eta > here.eta).all() and (far.energy > here.energy).all()
    core.step(np.where(ctx.action_mask, np.arange(ctx.actions.n)[::-1], -1).argmax(1))
    core.reset(9)
    assert np.array_equal(ctx.estimate([0], tasks).eta, here.eta)


@pytest.mark.parametrize("name", BASELINES)
def test_a_baseline_that_does_not_declare_needs_errands_acts_without_them(name):
    core, tr, _ = _context()
    policy = make_policy(name)
    policy.reset(1)
    ctx = decision_context(core.site, tr, policy.needs_errands)
    assert (ctx.free_at is None) == (not policy.needs_errands) == (name != "lookahead")
    for _ in range(20):
        actions = policy.act(ctx)
        assert ctx.action_mask[np.arange(ctx.n_robots), actions].all()
        tr = core.step(actions)
        ctx = decision_context(core.site, tr, policy.needs_errands)


@pytest.mark.parametrize("name", BASELINES)
def test_every_baseline_acts_from_the_context_alone(name):
    core, _, ctx = _context()
    policy = make_policy(name)
    policy.reset(1)
    first = policy.act(ctx)
    assert ctx.action_mask[np.arange(ctx.n_robots), first].all()
    core.step(first)  # the live site moves on and starts over: the context's answer stays
    core.reset(9)
    policy.reset(1)
    assert np.array_equal(policy.act(ctx), first)


@pytest.mark.parametrize("name", BASELINES)
def test_every_baseline_runs_on_a_hand_built_context(name):
    def ro(x, dtype=None):
        a = np.array(x, dtype=dtype)
        a.flags.writeable = False
        return a

    times = np.full((3, 5), 40.0)  # robot x block, the same from any start: the offers' times, 40 s elsewhere
    times[0, [4, 2]], times[1, 2] = (10.0, 30.0), 20.0

    def estimate(robots, tasks, start=None):  # a TaskEstimator's signature
        eta = times[np.ix_(robots, tasks)]
        return Estimates(eta, np.zeros(eta.shape, dtype=np.int64), np.zeros(eta.shape), np.zeros((*eta.shape, 2)))

    act = ActionLayout(2)
    mask = np.zeros((3, act.n), dtype=bool)
    mask[0, [0, 1, act.wait]] = True  # robot 0 may take block 4 or 2
    mask[1, [0, act.wait, act.recharge]] = True  # robot 1 may take block 2
    mask[2, act.cont] = True  # robot 2 is busy
    ctx = DecisionContext(
        n_robots=3, actions=act, time=12.0, comm_dropout=0.0,
        observation=ro(np.zeros((3, 4)), np.float32), action_mask=ro(mask),
        needs_decision=ro([True, True, False]), status=ro([Status.IDLE, Status.IDLE, Status.TO_DEPOT]),
        pos=ro(np.zeros((3, 2))), battery=ro([900.0, 900.0, 500.0]), battery_capacity=ro([1000.0] * 3),
        offers=ro([[4, 2], [2, -1], [-1, -1]]), offer_eta=ro([[10.0, 30.0], [20.0, 0.0], [0.0, 0.0]]),
        offer_valid=ro(mask[:, :2]), block_state=ro([BlockState.PLACED] * 2 + [BlockState.OPEN] * 3),
        task_queue=ro([2, 3, 4]), task=ro([-1, -1, -1]), payload_limit=ro([5.0] * 3), block_mass=ro([5.0] * 5),
        block_support=ro([-1] * 5), free_at=ro([12.0, 12.0, 20.0]), free_pos=ro(np.zeros((3, 2))), estimate=estimate,
    )
    policy = make_policy(name)
    policy.reset(0)
    actions = policy.act(ctx)
    assert mask[np.arange(3), actions].all() and actions[2] == act.cont
    if name == "ptq":  # robot 0 comes first and takes the queue's head
        assert actions.tolist()[:2] == [1, act.wait]
    if name in ("planner", "auction", "cbba", "lookahead"):  # cheapest assignment: robot 0 -> block 4, robot 1 -> block 2
        assert actions.tolist()[:2] == [0, 0]
