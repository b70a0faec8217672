"""Typed blocks with per-type depot stock (issue 10 §2): types assigned by layer, stripes or at
random; with ``site.depot_supply: typed`` a block is offered, fetched and picked only at a depot that
stocks its type."""

import numpy as np
import pytest

from arl.envs.codes import Status
from arl.envs.config import ConfigError, load_scenario
from arl.envs.layout import block_types
from arl.envs.site import Site
from arl.envs.structure import load_structure

TYPED = {"site": {"depot_supply": "typed"}, "blocks": {"n_types": 2}}


def test_types_follow_the_assignment():
    box = load_structure("box5x5x4")
    by_layer = block_types(load_scenario("site10x100", blocks={"n_types": 3}), box)
    assert np.array_equal(by_layer, box.cells[:, 2] % 3)
    stripes = block_types(load_scenario("site10x100", blocks={"n_types": 2, "assignment": "stripes"}), box)
    assert np.array_equal(stripes, (box.cells[:, 0] + box.cells[:, 1]) % 2)
    random = [block_types(load_scenario("site10x100", blocks={"n_types": 4, "assignment": "random", "seed": s}), box)
              for s in (1, 1, 2)]
    assert np.array_equal(random[0], random[1]) and not np.array_equal(random[0], random[2])
    assert set(random[0].tolist()) == {0, 1, 2, 3}
    assert (block_types(load_scenario("site10x100"), box) == 0).all()  # one type by default


def test_a_block_is_offered_and_picked_only_where_its_type_is_stocked():
    site = Site(load_scenario("site10x100", **TYPED))
    lay, st = site.layout, site.state
    types = block_types(site.cfg, site.structure)
    assert np.array_equal(st.block_type, types)
    assert np.array_equal(lay.supply, (np.arange(4)[:, None] % 2) == types[None, :])
    assert np.isinf(lay.carry_dist[~lay.supply]).all() and np.isfinite(lay.carry_dist[lay.supply]).all()
    rng = np.random.default_rng(0)
    site.reset(3)
    picks = 0
    while not (site.terminated or site.truncated):
        offered = st.offers >= 0
        assert lay.supply[st.offer_depot[offered], st.offers[offered]].all()
        picking = st.status == Status.PICKING
        assert lay.supply[st.depot[picking], st.task[picking]].all()
        picks += int(picking.sum())
        site.step(np.where(st.mask, rng.random(st.mask.shape), -1).argmax(1))
    assert site.terminated and picks > 0


def test_typed_supply_needs_a_depot_per_type():
    with pytest.raises(ConfigError, match=r"env.site.n_depots: must be >= env.blocks.n_types \(5\) with depot_supply typed"):
        Site(load_scenario("site10x100", site={"depot_supply": "typed"}, blocks={"n_types": 5}))
    with pytest.raises(ConfigError, match="env.blocks.assignment: 'rows' not allowed"):
        load_scenario("site10x100", blocks={"assignment": "rows"})
