import numpy as np
import pytest

from arl.envs.codes import CHARGE_ERRAND, DOWN, BlockState, Status
from arl.envs.config import load_scenario
from arl.envs.core import EnvCore
from arl.envs.observation import BACKLOG_FEATURES, ETA_SCALE, HEAVY_PRESSURE_CAP, TASK_SLOT_FEATURES


def sizes(**overrides):
    core = EnvCore(load_scenario("site_small", **overrides))
    tr = core.reset(0)
    return core, tr


def test_observation_size_independent_of_robots_and_blocks():
    a = EnvCore(load_scenario("site_small"))
    b = EnvCore(load_scenario("site10x100", decision={"n_candidates": 4}))
    assert a.obs.size == b.obs.size
    assert a.reset(0).observation.shape == (3, a.obs.size)
    assert b.reset(0).observation.shape == (10, b.obs.size)


@pytest.mark.parametrize("part", ["use_local", "use_task", "use_global"])
def test_each_part_can_be_switched_off(part):
    full, _ = sizes()
    core, tr = sizes(obs={part: False})
    removed = {"use_local": full.obs.local_size, "use_task": full.obs.task_size, "use_global": full.obs.global_size}[part]
    assert removed > 0 and core.obs.size == full.obs.size - removed
    assert tr.observation.shape[1] == core.obs.size


def test_task_slots_describe_offers():
    core, tr = sizes()
    site = core.site
    k = site.k
    start = core.obs.local_size
    slots = tr.observation[:, start : start + k * len(TASK_SLOT_FEATURES)].reshape(site.n, k, -1)
    valid = slots[..., TASK_SLOT_FEATURES.index("valid")]
    assert np.array_equal(valid.astype(bool), site.state.offer_valid)
    eta = slots[..., TASK_SLOT_FEATURES.index("eta")]
    assert np.allclose(eta * 60.0, site.state.offer_eta, atol=1e-3)
    assert np.array_equal(tr.action_mask[:, :k], site.state.offer_valid)


def test_global_part_is_broadcast_and_stale_between_broadcasts():
    core, tr = sizes(obs={"broadcast_period": 1000.0})
    g0 = tr.observation[:, -core.obs.global_size :].copy()
    for _ in range(10):
        tr = core.step(tr.action_mask.argmax(1))
    g1 = tr.observation[:, -core.obs.global_size :]
    assert np.array_equal(g0[:, :-1], g1[:, :-1])
    assert (g1[:, -1] > 0).all()
    assert core.site.n_placed > 0


def test_sensor_noise_only_perturbs_local_part():
    clean, tr_a = sizes()
    noisy, tr_b = sizes(faults={"sensor_noise": 0.5})
    loc = clean.obs.local_size
    assert not np.allclose(tr_a.observation[:, :loc], tr_b.observation[:, :loc])
    assert np.array_equal(tr_a.observation[:, loc:], tr_b.observation[:, loc:])
    assert np.array_equal(clean.site.state.pos, noisy.site.state.pos)


def test_state_shape():
    core, tr = sizes()
    assert tr.state.shape == (core.obs.state_size,)
    assert np.isfinite(tr.state).all() and np.isfinite(tr.observation).all()


def _rival_reference(core, obs, foresight=True):
    """s_rival recomputed from its definition: every robot's errand remainder from its own s_task,
    where the errand ends from the state, drive times over the layout's paths; without
    ``foresight`` every robot sets out now from where it is."""
    site, st, lay = core.site, core.site.state, core.site.layout
    n, k = site.n, site.k
    ready = obs[:, core.obs.local_size + k * len(TASK_SLOT_FEATURES)] * ETA_SCALE * foresight
    ends = np.where(CHARGE_ERRAND[st.status][:, None], lay.chargers[np.maximum(st.charger, 0)],
                    np.where((st.task >= 0)[:, None], lay.poses[np.maximum(st.pose, 0)], st.pos))
    ends = ends if foresight else st.pos
    own_dist, rival_dist = lay.path_lengths(st.pos, lay.depots), lay.path_lengths(ends, lay.depots)
    ref = np.zeros((n, 2 * k))
    for r in range(n):
        for j in np.flatnonzero(st.offers[r] >= 0):
            t, d = st.offers[r, j], st.offer_depot[r, j]
            own = own_dist[r, d] / st.max_speed[r]
            rivals = [q for q in range(n) if q != r and not DOWN[st.status[q]] and st.block_mass[t] <= st.payload_limit[q]]
            arrive = np.array([ready[q] + rival_dist[q, d] / st.max_speed[q] for q in rivals])
            if len(arrive):
                ref[r, 2 * j] = np.clip((own - arrive.min()) / ETA_SCALE, -1, 1)
            ref[r, 2 * j + 1] = (arrive < own).sum() / max(1, n - 1)
    return ref


RIVAL_CASES = {
    "heavy_fleet": ({"fleet": {"n_heavy": 2}, "blocks": {"n_types": 2, "heavy_mass": 12.0}},
                    {Status.TO_DEPOT, Status.PLACING}),
    "faults_and_charging": ({"robot": {"battery_capacity": 1500.0}, "faults": {"downtime_fraction": 0.2}},
                            {Status.TO_CHARGER, Status.CHARGING, Status.FAILED}),
}


@pytest.mark.parametrize("case", sorted(RIVAL_CASES))
def test_rival_part_follows_its_definition(case):
    overrides, statuses = RIVAL_CASES[case]
    core = EnvCore(load_scenario("site10x100", obs={"use_rivals": True}, **overrides))
    tr = core.reset(3)
    k = core.site.k
    assert core.obs.size == EnvCore(load_scenario("site10x100")).obs.size + 2 * k
    seen, foresight_matters = set(), False
    for _ in range(150):
        st = core.site.state
        part = tr.observation[:, -2 * k:]
        assert np.allclose(part, _rival_reference(core, tr.observation), atol=1e-4)
        seen |= set(st.status.tolist())
        foresight_matters |= not np.allclose(part, _rival_reference(core, tr.observation, foresight=False), atol=1e-4)
        tr = core.step(tr.action_mask.argmax(1))
    assert statuses <= seen and foresight_matters


def test_rival_part_of_a_lone_robot_is_zero():
    core = EnvCore(load_scenario("site_small", n_robots=1, obs={"use_rivals": True}))
    tr = core.reset(0)
    assert (core.site.state.offers >= 0).any() and (tr.observation[:, -2 * core.site.k:] == 0).all()


@pytest.mark.parametrize("classes,deliveries", [(False, False), (True, True), (False, True)])
def test_rival_columns_belong_to_the_slots(classes, deliveries):
    obs = EnvCore(load_scenario("site_small", obs={"use_rivals": True, "use_classes": classes,
                                                   "use_deliveries": deliveries})).obs
    k = obs.k
    slots, context = obs.slot_layout()
    rival_columns = obs.size - 2 * k + np.arange(2 * k)
    assert (slots[:, -2:] == rival_columns.reshape(k, 2)).all() and not set(rival_columns) & set(context)
    assert sorted(np.concatenate([slots.ravel(), context])) == list(range(obs.size))


def _backlog_reference(st):
    """s_backlog recomputed block by block and robot by robot from its definition."""
    light_limit, heaviest = st.payload_limit.min(), st.block_mass.max()
    waiting = [t for t in range(len(st.block_state)) if st.block_state[t] in (BlockState.LOCKED, BlockState.OPEN)]
    heavy = [t for t in waiting if st.block_mass[t] > light_limit]
    heavy_open = [t for t in heavy if st.block_state[t] == BlockState.OPEN]
    up = [r for r in range(len(st.status)) if not DOWN[st.status[r]]]
    lifters = [r for r in up if st.payload_limit[r] >= heaviest]
    if not heavy:
        pressure = 0.0
    elif not lifters:
        pressure = 1.0
    else:
        pressure = min(1.0, len(heavy) / len(lifters) / (len(waiting) / max(1, len(up))) / HEAVY_PRESSURE_CAP)
    return np.array([pressure, min(1.0, len(heavy_open) / max(1, len(lifters))), len(heavy) / len(st.block_state)])


def test_backlog_part_follows_its_definition():
    heavy = {"fleet": {"n_heavy": 2}, "blocks": {"n_types": 2, "heavy_mass": 12.0},
             "faults": {"downtime_fraction": 0.3, "mean_repair_time": 40.0}}
    core = EnvCore(load_scenario("site10x100", obs={"use_backlog": True}, **heavy))
    tr = core.reset(5)
    n_part = len(BACKLOG_FEATURES)
    assert core.obs.size == EnvCore(load_scenario("site10x100", **heavy)).obs.size + n_part
    seen, lifter_down = [], False
    for _ in range(300):
        st = core.site.state
        ref = _backlog_reference(st)
        assert np.allclose(tr.observation[:, -n_part:], ref[None], atol=1e-6)
        seen.append(ref)
        lifter_down |= bool(DOWN[st.status[st.payload_limit >= st.block_mass.max()]].any())
        tr = core.step(tr.action_mask.argmax(1))
    seen = np.array(seen)
    assert lifter_down and (seen[:, 0] == 1).any() and ((seen[:, 0] > 0) & (seen[:, 0] < 1)).any()
    assert (seen[:, 1] > 0).any() and (np.diff(seen[:, 2]) < 0).any()


def test_backlog_part_with_every_lifter_down_and_with_nothing_waiting():
    core = EnvCore(load_scenario("site10x100", obs={"use_backlog": True}, fleet={"n_heavy": 2},
                                 blocks={"n_types": 2, "heavy_mass": 12.0}))
    core.reset(0)
    st = core.site.state
    lifters = np.flatnonzero(st.payload_limit >= st.block_mass.max())
    heavy = st.block_mass > st.payload_limit.min()
    assert len(lifters) == 2 and (st.block_state[heavy] == BlockState.LOCKED).all()
    st.status[lifters] = Status.FAILED
    part = core.obs.observe([0])[0, :, -len(BACKLOG_FEATURES):]
    assert np.allclose(part, [1.0, 0.0, heavy.sum() / len(heavy)])
    st.block_state[np.flatnonzero(heavy)[0]] = BlockState.OPEN
    assert np.allclose(core.obs.observe([0])[0, :, -len(BACKLOG_FEATURES):], [1.0, 1.0, heavy.sum() / len(heavy)])
    st.block_state[:] = BlockState.PLACED
    assert (core.obs.observe([0])[0, :, -len(BACKLOG_FEATURES):] == 0).all()


def test_backlog_part_is_zero_when_every_robot_lifts_every_block():
    core = EnvCore(load_scenario("site_small", obs={"use_backlog": True}, blocks={"n_types": 2}))
    tr = core.reset(0)
    assert len(set(core.site.state.block_type.tolist())) == 2
    for _ in range(20):
        assert (tr.observation[:, -len(BACKLOG_FEATURES):] == 0).all()
        tr = core.step(tr.action_mask.argmax(1))


def test_backlog_columns_are_context():
    obs = EnvCore(load_scenario("site_small", obs={"use_backlog": True, "use_classes": True, "use_rivals": True})).obs
    slots, context = obs.slot_layout()
    backlog_columns = obs.size - len(BACKLOG_FEATURES) + np.arange(len(BACKLOG_FEATURES))
    assert set(backlog_columns) <= set(context) and not set(backlog_columns) & set(slots.ravel())
    assert sorted(np.concatenate([slots.ravel(), context])) == list(range(obs.size))
