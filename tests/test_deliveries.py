"""Material deliveries (issue 10 §2): the schedule, stock accounting, offers, observations."""

import numpy as np
import pytest

from arl.envs.codes import BlockState
from arl.envs.config import ConfigError, load_scenario
from arl.envs.core import EnvCore
from arl.envs.deliveries import UNLIMITED, draw_schedule
from arl.envs.observation import ETA_SCALE
from arl.envs.scenario import Scenario
from arl.envs.structure import load_structure

DELIVERIES = {"initial": 0.2, "batch": 8, "interval": 25.0, "seed": 3}


def _scenario(**over):
    cfg = load_scenario("site10x100", **over)
    return Scenario(cfg, load_structure(cfg.structure))


def test_without_deliveries_every_depot_is_unlimited_and_nothing_arrives():
    sched = _scenario().deliveries
    assert (sched.initial == UNLIMITED).all() and len(sched.times) == 0 and sched.last == 0.0


@pytest.mark.parametrize("supply", ["all", "nearest", "typed"])
def test_schedule_delivers_each_depots_share_once_in_time_order(supply):
    sc = _scenario(deliveries=DELIVERIES, site={"depot_supply": supply, "n_depots": 4}, blocks={"n_types": 2})
    sched = sc.deliveries
    share = np.bincount(sc.layout.carry_dist.argmin(axis=0), minlength=4)
    delivered = np.bincount(sched.depots, weights=sched.counts, minlength=4)
    assert np.array_equal(sched.initial + delivered, share) and share.sum() == sc.n_blocks
    assert (np.diff(sched.times) >= 0).all() and (sched.counts <= DELIVERIES["batch"]).all()
    assert np.array_equal(sched.initial, np.floor(0.2 * share))
    for d in range(4):  # gaps between one depot's deliveries lie in [0.5, 1.5] x interval
        gaps = np.diff(np.concatenate([[0.0], sched.times[sched.depots == d]]))
        assert ((gaps >= 12.5) & (gaps <= 37.5)).all()
    again = draw_schedule(sc.cfg.deliveries, sc.layout.carry_dist)
    assert np.array_equal(again.times, sched.times) and np.array_equal(again.depots, sched.depots)
    other = _scenario(deliveries={**DELIVERIES, "seed": 4}, site={"depot_supply": supply}, blocks={"n_types": 2})
    assert not np.array_equal(other.deliveries.times, sched.times)


def test_lower_bound_and_time_limit_wait_for_the_last_delivery():
    slow = _scenario(deliveries={**DELIVERIES, "interval": 200.0})
    assert slow.completion_lower_bound() > slow.deliveries.last > _scenario().completion_lower_bound()
    assert float(slow.parameters["time_limit"]) == pytest.approx(3.0 * slow.completion_lower_bound())


def test_bad_delivery_config_names_the_field():
    with pytest.raises(ConfigError, match="env.deliveries.initial"):
        load_scenario("site10x100", deliveries={"initial": 1.5})
    with pytest.raises(ConfigError, match="env.deliveries.batch"):
        load_scenario("site10x100", deliveries={"batch": 0})


def _first_slot_rollout(core, seed, check):
    tr = core.reset(seed)
    while not (core.site.terminated or core.site.truncated):
        check(core, tr)
        tr = core.step(np.where(tr.action_mask[:, 0], 0, tr.action_mask.argmax(-1)))
    check(core, tr)


def test_picks_never_exceed_what_has_arrived_and_offers_only_come_from_stocked_depots():
    core = EnvCore(load_scenario("site10x100", deliveries=DELIVERIES))
    sched = core.site.scenario.deliveries
    seen = {"stockout": False}

    def check(core, tr):
        st = core.site.state
        arrived = sched.initial.sum() + sched.counts[sched.times <= core.site.time + 1e-9].sum()
        picked = np.isin(st.block_state, (BlockState.CARRIED, BlockState.PLACED)).sum()
        assert arrived - st.depot_stock.sum() == picked
        assert (st.depot_stock >= st.depot_load).all()
        offered = st.offers >= 0
        depots = st.offer_depot[offered]
        assert (st.depot_stock[depots] > st.depot_load[depots]).all(), "offered from a depot without free stock"
        seen["stockout"] |= bool((st.depot_stock == st.depot_load).all() and (st.status == 0).any())

    _first_slot_rollout(core, 1, check)
    assert core.site.terminated and core.site.time > sched.last
    assert seen["stockout"], "the scenario never ran out of stock: the test does not exercise waiting for deliveries"


def test_deliveries_are_deterministic_and_slower_than_full_stock():
    cfg = load_scenario("site10x100", deliveries=DELIVERIES)
    times = []
    for _ in range(2):
        core = EnvCore(cfg)
        _first_slot_rollout(core, 5, lambda *_: None)
        times.append(core.site.time)
    full = EnvCore(load_scenario("site10x100"))
    _first_slot_rollout(full, 5, lambda *_: None)
    assert times[0] == times[1] > full.site.time


def test_delivery_observation_part():
    core = EnvCore(load_scenario("site10x100", obs={"use_deliveries": True}, deliveries=DELIVERIES))
    plain = EnvCore(load_scenario("site10x100", deliveries=DELIVERIES))
    k = core.site.actions.k
    tr = core.reset(2)
    assert tr.observation.shape[-1] == plain.reset(2).observation.shape[-1] + 2 + k
    sched, st = core.site.scenario.deliveries, core.site.state
    part = tr.observation[:, -(2 + k):]
    assert np.allclose(part[:, 0], 1 - sched.initial.sum() / 100)
    assert np.allclose(part[:, 1], min(sched.times[0] / ETA_SCALE, 1.0))
    filled = st.offers >= 0
    free = np.minimum((st.depot_stock - st.depot_load) / DELIVERIES["batch"], 1.0)
    assert np.allclose(part[:, 2:][filled], free[st.offer_depot[filled]]) and (part[:, 2:][~filled] == 0).all()
    none = EnvCore(load_scenario("site10x100", obs={"use_deliveries": True})).reset(2).observation[:, -(2 + k):]
    assert (none[:, 0] == 0).all() and (none[:, 1] == 1).all() and set(np.unique(none[:, 2:])) <= {0.0, 1.0}


def test_torchrl_env_with_deliveries_passes_check_env_specs():
    from torchrl.envs.utils import check_env_specs

    import arl

    env = arl.make_env("site_small", batch_size=(2,), obs={"use_deliveries": True},
                       deliveries={"initial": 0.3, "batch": 2, "interval": 5.0})
    check_env_specs(env)


def test_rendering_writes_the_depot_stock_only_with_deliveries():
    from arl.envs.render import render_site

    images = []
    for over in ({}, {"deliveries": DELIVERIES}):
        core = EnvCore(load_scenario("site10x100", **over))
        core.reset(0)
        images.append(render_site(core.site))
    assert images[0].shape == images[1].shape and not np.array_equal(images[0], images[1])
