"""Heterogeneous fleets (issue 10 §2): the last ``fleet.n_heavy`` robots are slow heavy carriers;
blocks of the last type can weigh more than a standard robot carries, and then only heavy robots
are offered, fetch and carry them; the time limit allows for the few carriers."""

import numpy as np
import pytest

from arl.envs.codes import BlockState, Status
from arl.envs.config import ConfigError, load_scenario
from arl.envs.scenario import Scenario
from arl.envs.site import Site
from arl.envs.structure import load_structure

HEAVY = {"site": {"depot_supply": "typed"}, "blocks": {"n_types": 2, "heavy_mass": 15.0}, "fleet": {"n_heavy": 3}}


def test_the_heavy_class_has_its_own_parameters_and_bodies():
    site = Site(load_scenario("site10x100", **HEAVY))
    site.reset(0)
    st, fleet, robot = site.state, site.cfg.fleet, site.cfg.robot
    heavy = np.arange(10) >= 7
    assert (st.max_speed[heavy] == fleet.heavy_speed).all() and (st.max_speed[~heavy] == robot.max_speed).all()
    assert (st.battery_capacity[heavy] == fleet.heavy_battery).all() and (st.battery[heavy] == fleet.heavy_battery).all()
    assert (st.payload_limit[heavy] == fleet.heavy_payload).all() and (st.payload_limit[~heavy] == 5.0).all()
    assert [b.mass for b in site.bodies] == st.empty_mass.tolist() == [robot.mass] * 7 + [fleet.heavy_mass] * 3
    assert (st.block_mass[st.block_type == 1] == 15.0).all() and (st.block_mass[st.block_type == 0] == 5.0).all()


def test_only_heavy_robots_are_offered_and_carry_heavy_blocks():
    site = Site(load_scenario("site10x100", **HEAVY))
    st = site.state
    heavy_block = st.block_mass > 5.0
    light_robot = st.payload_limit < 15.0
    rng = np.random.default_rng(1)
    site.reset(2)
    carried = 0
    while not (site.terminated or site.truncated) and site.time < 200:
        offered = st.offers[light_robot]
        assert not heavy_block[offered[offered >= 0]].any()
        busy = light_robot & (st.task >= 0)
        assert not heavy_block[st.task[busy]].any()
        carried += int((st.carry & ~light_robot & heavy_block[np.maximum(st.task, 0)]).sum())
        site.step(np.where(st.mask, rng.random(st.mask.shape), -1).argmax(1))
    assert carried > 0


def test_the_time_limit_allows_for_the_few_heavy_carriers():
    box = load_structure("box5x5x4")
    plain = Scenario(load_scenario("site10x100"), box)
    heavy = Scenario(load_scenario("site10x100", **HEAVY), box)
    bound = heavy.completion_lower_bound()
    assert bound > plain.completion_lower_bound()
    par, lay = heavy.parameters, heavy.layout
    blocks = par["block_mass"] > 5.0
    handling = 2.0 + 3.0 + heavy.block_z[blocks] * 1.0
    assert bound >= (lay.carry_dist.min(axis=0)[blocks] / 1.0 + handling).sum() / 3 - 1e-9


@pytest.mark.parametrize(
    "overrides, message",
    [
        ({"fleet": {"n_heavy": 11}}, "env.fleet.n_heavy: must be <= env.n_robots (10), got 11"),
        ({"blocks": {"heavy_mass": 15.0}}, "env.blocks.heavy_mass: needs env.blocks.n_types >= 2"),
        ({"blocks": {"n_types": 2, "heavy_mass": 15.0}}, "env.blocks.heavy_mass: 15.0 kg blocks exceed every robot's payload"),
    ],
)
def test_fleets_that_cannot_build_are_refused(overrides, message):
    with pytest.raises(ConfigError) as err:
        Scenario(load_scenario("site10x100", **overrides), load_structure("box5x5x4"))
    assert message in str(err.value)


def test_s_class_shows_the_robot_class_and_each_slot_block_type_and_mass():
    from arl.envs.core import EnvCore

    plain = EnvCore(load_scenario("site10x100", **HEAVY))
    core = EnvCore(load_scenario("site10x100", obs={"use_classes": True}, **HEAVY))
    k = core.cfg.decision.n_candidates
    assert core.obs.size == plain.obs.size + 2 + 2 * k  # off by default: the shipped layout is unchanged
    rng = np.random.default_rng(0)
    tr = core.reset(1)
    st = core.site.state
    for _ in range(60):
        c = tr.observation[:, -(2 + 2 * k):]
        assert np.allclose(c[:, 0], st.max_speed / 1.5, atol=1e-6)
        assert np.array_equal(c[:, 1], (st.payload_limit >= 15.0).astype(np.float32))
        offered = st.offers >= 0
        block = np.maximum(st.offers, 0)
        assert np.allclose(c[:, 2 : 2 + k], np.where(offered, st.block_type[block], 0.0), atol=1e-6)
        assert np.allclose(c[:, 2 + k :], np.where(offered, st.block_mass[block] / 15.0, 0.0), atol=1e-6)
        tr = core.step(np.where(tr.action_mask, rng.random(tr.action_mask.shape), -1).argmax(1))


def test_the_torchrl_env_with_s_class_passes_its_spec_check():
    from torchrl.envs.utils import check_env_specs

    import arl

    env = arl.make_env("site_small", batch_size=(2,), obs={"use_classes": True}, blocks={"n_types": 2})
    check_env_specs(env)


def test_rendering_shows_block_types_heavy_carriers_and_a_legend():
    from arl.envs.render import _type_colour, render_site

    site = Site(load_scenario("site10x100", **HEAVY))
    site.reset(1)
    rng = np.random.default_rng(0)
    while not (site.state.block_state[site.state.block_type == 1] == BlockState.PLACED).any():
        site.step(np.where(site.state.mask, rng.random(site.state.mask.shape), -1).argmax(1))
    img = render_site(site, size=480)
    assert img.shape == (480 + 62, 480, 3)
    colours = {tuple(c) for c in img.reshape(-1, 3).tolist()}
    assert _type_colour(1) in colours and _type_colour(0) in colours  # legend swatches at least
    site_colours = {tuple(c) for c in img[:480].reshape(-1, 3).tolist()}
    assert _type_colour(1, 0.5) in site_colours  # the first type-1 block placed: layer 1, its column half as high as the structure
