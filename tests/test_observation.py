import numpy as np
import pytest

from arl.envs.config import load_scenario
from arl.envs.core import EnvCore
from arl.envs.observation import TASK_SLOT_FEATURES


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
