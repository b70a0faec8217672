import numpy as np
import pytest

from arl.envs.codes import Event
from arl.envs.config import load_scenario
from arl.envs.core import BatchCore
from arl.envs.foresight import LEAD_HORIZON, remaining, rival_leads
from arl.envs.masks import refresh_masks
from arl.envs.site import BlockState, Site, Status
from arl.envs.state import STATE_FIELDS

from conftest import random_legal, run_random


def test_random_episode_completes_with_consistent_accounting(small_site):
    def check(site):
        counts = site.block_counts()
        assert sum(counts.values()) == site.n_blocks
        e = site.state.energy
        assert np.all(e >= 0)

    steps = run_random(small_site, seed=3, check=check)
    m = small_site.episode_metrics()
    assert small_site.terminated and m["success"] == 1.0 and steps > 0
    assert m["energy"] == pytest.approx(m["energy_motion"] + m["energy_idle"] + m["energy_lift"])
    s = small_site.structure
    centre = small_site.layout.block_height - s.block_size / 2
    lift = (s.block_mass * 9.81 * centre / small_site.cfg.energy.lift_efficiency).sum()
    assert m["energy_lift"] == pytest.approx(lift)
    assert m["tct"] == small_site.time < small_site.time_limit


def test_time_limit_comes_from_physics_lower_bound():
    site = Site(load_scenario("site10x100"))
    lb = site.scenario.completion_lower_bound()
    assert site.time_limit == pytest.approx(3.0 * lb)
    fixed = Site(load_scenario("site10x100", episode={"time_limit": 50.0}))
    assert fixed.time_limit == 50.0


def test_truncation_at_time_limit():
    site = Site(load_scenario("site_small", episode={"time_limit": 15.0}))
    run_random(site, seed=0)
    assert site.truncated and not site.terminated and site.time == pytest.approx(15.0)


def test_busy_robot_may_only_continue_and_idle_may_choose(small_site):
    small_site.reset(0)
    mask = small_site.state.mask
    assert mask[:, : small_site.k].any(axis=1).all() and not mask[:, small_site.actions.cont].any()
    small_site.step(np.zeros(small_site.n, dtype=int) + np.arange(small_site.n))
    mask = small_site.state.mask
    busy = ~small_site.needs_decision
    assert busy.any()
    assert (mask[busy].sum(axis=1) == 1).all() and mask[busy, small_site.actions.cont].all()


def test_conflict_tie_break_by_eta(small_site):
    small_site.reset(1)
    task = small_site.state.offers[0, 0]
    slots = [int(np.flatnonzero(small_site.state.offers[r] == task)[0]) for r in range(small_site.n)]
    etas = [small_site.state.offer_eta[r, slots[r]] for r in range(small_site.n)]
    ev = small_site.step(np.array(slots))
    winner = int(np.argmin(etas))
    assert small_site.state.task[winner] == task and small_site.state.block_owner[task] == winner
    losers = [r for r in range(small_site.n) if r != winner]
    assert ev["conflicts"][losers].tolist() == [1.0] * len(losers) and ev["conflicts"][winner] == 0
    assert small_site.needs_decision[losers].all() and ev["elapsed"][0] == 0.0


def test_illegal_actions_are_mapped_and_counted(small_site):
    small_site.reset(0)
    small_site.step(np.full(small_site.n, small_site.actions.cont))
    assert small_site.state.invalid_actions == small_site.n
    assert not small_site.needs_decision.all() or small_site.time > 0


def test_downtime_fraction_is_met_on_average():
    cfg = load_scenario("site10x100", faults={"downtime_fraction": 0.2, "mean_repair_time": 10.0})
    from arl.envs.faults import draw_schedule

    rng = np.random.default_rng(0)
    horizon = 20_000.0
    sched = draw_schedule(cfg.faults, 10, horizon, rng)
    down = sum(min(e, horizon) - s for robot in sched.downtime for s, e in robot) / (10 * horizon)
    assert down == pytest.approx(0.2, abs=0.02)


def test_failed_robot_stops_drops_block_and_task_reopens():
    cfg = load_scenario("site_small", faults={"downtime_fraction": 0.3, "mean_repair_time": 15.0})
    site = Site(cfg)
    seen_drop = False
    for seed in range(20):
        site.reset(seed)
        policy_rng = np.random.default_rng(seed)
        while not (site.terminated or site.truncated):
            carrying_before = site.state.carry.copy()
            tasks_before = site.state.task.copy()
            pos_before = site.state.pos.copy()
            down_before = site.state.status >= Status.FAILED
            mask = site.state.mask
            site.step(np.where(mask, policy_rng.random(mask.shape), -1).argmax(1))
            still_down = down_before & (site.state.status >= Status.FAILED)
            assert np.allclose(site.state.pos[still_down], pos_before[still_down])
            newly_down = (site.state.status >= Status.FAILED) & ~down_before
            for r in np.flatnonzero(newly_down & carrying_before):
                t = tasks_before[r]
                assert site.state.block_state[t] in (BlockState.OPEN, BlockState.CLAIMED, BlockState.CARRIED, BlockState.PLACED)
                assert site.state.task[r] == -1 and not site.state.carry[r]
                seen_drop = True
        if seen_drop:
            break
    assert seen_drop


def test_permanent_failures_keep_episode_running():
    cfg = load_scenario("site_small", faults={"permanent_fraction": 0.34})
    site = Site(cfg)
    run_random(site, seed=2)
    assert (site.state.status == Status.DEAD).sum() == 1
    assert site.terminated or site.truncated
    assert site.episode_metrics()["blocks_placed"] > 0


def test_comm_dropout_makes_global_snapshots_stale():
    full = Site(load_scenario("site_small", faults={"comm_dropout": 1.0}))
    full.reset(0)
    full.step(full.state.mask.argmax(1))
    run_random(full, seed=0)
    assert (full.state.snapshot_time == 0.0).all()
    none = Site(load_scenario("site_small"))
    run_random(none, seed=0)
    assert (none.state.snapshot_time > 0).all()


def test_battery_within_bounds_and_recharge_restores(small_site):
    small_site.reset(0)
    cap = small_site.cfg.robot.battery_capacity
    small_site.state.battery[:] = 0.3 * cap
    refresh_masks(small_site.store, [small_site.row])
    small_site.step(np.full(small_site.n, small_site.actions.recharge))
    assert (small_site.state.status != Status.IDLE).all()
    full = np.zeros(small_site.n, dtype=bool)
    for _ in range(200):
        wait = np.where(small_site.needs_decision, small_site.actions.wait, small_site.actions.cont)
        small_site.step(wait)
        assert ((small_site.state.battery >= 0) & (small_site.state.battery <= cap)).all()
        full |= small_site.state.battery > 0.99 * cap
        if full.all():
            break
    assert full.all()
    assert small_site.state.energy[:, 0].sum() > 0


def test_robots_never_enter_the_structure(small_site):
    hx, hy = small_site.layout.keepout
    r = small_site.cfg.robot.radius

    def check(site):
        inside = (np.abs(site.state.pos[:, 0]) < hx - r - 0.05) & (np.abs(site.state.pos[:, 1]) < hy - r - 0.05)
        assert not inside.any()

    for seed in range(3):
        run_random(small_site, seed=seed, check=check)


def test_determinism_same_seed_same_trajectory():
    def trace(seed):
        site = Site(load_scenario("site_small", faults={"downtime_fraction": 0.1, "sensor_noise": 0.1}))
        out = []
        run_random(site, seed=seed, check=lambda s: out.append((s.time, s.state.pos.copy(), s.state.battery.copy())))
        return out, site.episode_metrics()

    a, ma = trace(5)
    b, mb = trace(5)
    c, _ = trace(6)
    assert len(a) == len(b) and all(x[0] == y[0] and np.array_equal(x[1], y[1]) for x, y in zip(a, b))
    assert ma == pytest.approx(mb, nan_ok=True)
    assert len(a) != len(c) or any(not np.array_equal(x[1], y[1]) for x, y in zip(a, c))


def test_timed_phases_last_their_configured_time():
    site = Site(load_scenario("site10x100"))
    task = site.cfg.task
    entered = {}
    durations = []
    serve, finish = site._serve_depot, site._finish_pick

    def spy_serve(d):
        serve(d)
        for r in np.flatnonzero(site.state.status == Status.PICKING):
            entered.setdefault(int(r), site.time)

    def spy_finish(r):
        durations.append(site.time - entered.pop(r))
        finish(r)

    site._serve_depot, site._finish_pick = spy_serve, spy_finish
    run_random(site, seed=0)
    assert len(durations) > 50
    assert min(durations) >= task.pick_time - 1e-6
    assert max(durations) <= task.pick_time + site.cfg.physics.dt + 1e-6


def test_site_arrays_stay_views_of_the_shared_store():
    """Site logic writes its state in place, so the batched physics and observations see it."""
    from arl.envs.store import SiteStore
    from arl.envs.structure import load_structure

    cfg = load_scenario("site_small", faults={"downtime_fraction": 0.2, "permanent_fraction": 0.34})
    store = SiteStore(cfg, load_structure(cfg.structure), 2)
    sites = [Site(cfg, store=store, row=b) for b in range(2)]
    for b, site in enumerate(sites):
        run_random(site, seed=b, max_steps=40)
        for f in STATE_FIELDS:
            view, shared = getattr(site.state, f.name), getattr(store, f.name)
            assert np.shares_memory(view, shared) and np.array_equal(view, shared[b]), f.name


def test_marginal_event_pays_the_lead_a_robot_held_when_it_claimed_the_task():
    core = BatchCore(load_scenario("site10x100", fleet={"n_heavy": 2}, blocks={"n_types": 2, "heavy_mass": 12.0},
                                   faults={"downtime_fraction": 0.2}), n_sites=3)
    rows = np.arange(3)
    tr = core.reset(rows, [4, 5, 6])
    st, k = core.store, core.sites[0].k
    rng = np.random.default_rng(0)
    held, pays = {}, []
    for _ in range(400):
        actions = np.stack([random_legal(m, rng) for m in tr.action_mask])
        lead = -rival_leads(st, rows, remaining(st, rows))[0]  # as the robots see their sites
        offers = st.offers.copy()
        tr = core.step(rows, actions)
        for b, r in zip(*np.nonzero(actions < k)):
            t = offers[b, r, actions[b, r]]
            if st.block_owner[b, t] == r:  # won the claim (the block was open before the step)
                held[b, r] = min(1.0, max(0.0, lead[b, r, actions[b, r]] / LEAD_HORIZON))
                assert st.task[b, r] != t or st.claim_lead[b, r] == lead[b, r, actions[b, r]]
        done = tr.events[Event.TASKS_COMPLETED]
        for b, r in zip(*np.nonzero(done)):
            assert tr.events[Event.MARGINAL][b, r] == pytest.approx(held.pop((b, r)))
            pays.append(tr.events[Event.MARGINAL][b, r])
        assert np.all(tr.events[Event.MARGINAL][done == 0] == 0)
        assert np.all(st.claim_lead[st.task < 0] == 0)
        if (tr.terminated | tr.truncated).any():
            break
    pays = np.array(pays)
    assert len(pays) > 100 and (pays == 0).any() and (pays == 1).any() and ((pays > 0) & (pays < 1)).any()


def test_a_lone_robot_earns_the_full_marginal_event_for_every_block():
    site = Site(load_scenario("site_small", n_robots=1))
    totals = {Event.TASKS_COMPLETED: 0.0, Event.MARGINAL: 0.0}

    def add(s):
        for name in totals:
            totals[name] += s.events[name].sum()

    run_random(site, seed=2, check=add)
    assert totals[Event.TASKS_COMPLETED] > 0 and totals[Event.MARGINAL] == totals[Event.TASKS_COMPLETED]
