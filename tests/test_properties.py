"""Property tests: invariants of the simulation over random structures, actions and faults."""

import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arl.envs.config import load_scenario
from arl.envs.deliveries import UNLIMITED
from arl.envs.site import DOWN, BlockState, Site, Status
from arl.envs.structure import structure_from_dict


@st.composite
def structures(draw):
    nx, ny = draw(st.integers(1, 3)), draw(st.integers(1, 3))
    heights = draw(st.lists(st.integers(0, 3), min_size=nx * ny, max_size=nx * ny).filter(any))
    top = max(heights)
    layers = [
        "\n".join("".join("#" if heights[y * nx + x] > z else "." for x in range(nx)) for y in range(ny))
        for z in range(top)
    ]
    return structure_from_dict({"name": "random", "layers": layers})


faults = st.fixed_dictionaries(
    {
        "downtime_fraction": st.sampled_from([0.0, 0.1, 0.3]),
        "mean_repair_time": st.sampled_from([5.0, 20.0]),
        "permanent_fraction": st.sampled_from([0.0, 0.34]),
        "comm_dropout": st.sampled_from([0.0, 0.5]),
        "sensor_noise": st.sampled_from([0.0, 0.1]),
    }
)


# scenario features of issue 10: typed depot stock, a heavy block type with one heavy carrier, deliveries
features = st.sampled_from([
    {},
    {"site": {"depot_supply": "typed"}, "blocks": {"n_types": 2}},
    {"blocks": {"n_types": 2, "assignment": "stripes", "heavy_mass": 10.0}, "fleet": {"n_heavy": 1}},
    {"deliveries": {"initial": 0.3, "batch": 2, "interval": 8.0}},
    {"site": {"depot_supply": "typed"}, "blocks": {"n_types": 2}, "deliveries": {"initial": 0.0, "batch": 1, "interval": 5.0}},
])


@settings(max_examples=int(os.environ.get("ARL_HYPOTHESIS_EXAMPLES", 60)), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(structure=structures(), fault=faults, seed=st.integers(0, 2**16), n_robots=st.integers(1, 4), feature=features)
def test_invariants_hold_at_every_step(structure, fault, seed, n_robots, feature):
    cfg = load_scenario("site_small", n_robots=n_robots, faults=fault, **feature)
    site = Site(cfg, structure)
    site.reset(seed)
    rng = np.random.default_rng(seed)
    cap = site.state.battery_capacity
    r = cfg.robot.radius
    fence = np.array(structure.footprint) * structure.block_size / 2
    placed_before = site.state.block_state == BlockState.PLACED
    energy_before = site.state.energy.sum()
    steps = 0
    while not (site.terminated or site.truncated) and steps < 3000:
        mask = site.state.mask
        assert mask.any(axis=1).all()
        down_before = DOWN[site.state.status].copy()
        dead_before = site.state.status == Status.DEAD
        placing_before = site.state.status == Status.PLACING
        pos_before = site.state.pos.copy()
        site.step(np.where(mask, rng.random(mask.shape), -1.0).argmax(1))
        steps += 1
        placed = site.state.block_state == BlockState.PLACED
        assert (placed | ~placed_before).all(), "a placed block was removed"
        new = placed & ~placed_before
        support = site.structure.support[new]
        assert ((support < 0) | placed[np.maximum(support, 0)]).all(), "placed without support"
        assert site.n_placed == int(placed.sum()), "a block was placed twice or counted wrong"
        counts = site.block_counts()
        assert counts["placed"] + counts["open"] + counts["in_transit"] == site.n_blocks
        assert counts["in_transit"] == int(site.state.carry.sum())
        energy = site.state.energy.sum()
        assert energy >= energy_before - 1e-9
        assert ((site.state.battery >= 0) & (site.state.battery <= cap)).all()
        still_down = down_before & DOWN[site.state.status]
        assert np.allclose(site.state.pos[still_down], pos_before[still_down]), "a failed robot moved"
        assert site.terminated == (site.n_placed == site.n_blocks)
        assert (site.state.status[dead_before] == Status.DEAD).all(), "a dead robot came back"
        slop = site.space.collision_slop  # pymunk lets shapes overlap this much (0.1 m) before it pushes them apart
        inside = (np.abs(site.state.pos[:, 0]) < fence[0] + r - slop) & (np.abs(site.state.pos[:, 1]) < fence[1] + r - slop)
        assert not inside.any(), "a robot overlaps the structure"
        placing = (site.state.status == Status.PLACING) & ~placing_before
        if placing.any():  # checked when placing starts; robots nearby may nudge a placer a little
            gap = np.linalg.norm(site.layout.block_xy[site.state.task[placing]] - site.state.pos[placing], axis=1)
            assert (gap <= cfg.robot.reach + 0.05).all(), "placed from beyond reach"
        bodies = np.array([tuple(b.position) for b in site.bodies])  # down robots keep their place
        assert np.allclose(bodies, site.state.pos), "robot state and pymunk bodies disagree"
        assert tuple(site.space.static_body.velocity) == (0.0, 0.0), "walls and blocks were set in motion"
        held = site.state.task >= 0
        assert (site.state.block_mass[site.state.task[held]] <= site.state.payload_limit[held]).all(), "a block too heavy for its robot"
        fetching = held & (site.state.depot >= 0)
        assert site.layout.supply[site.state.depot[fetching], site.state.task[fetching]].all(), "fetched where not stocked"
        assert (site.state.depot_stock >= site.state.depot_load).all(), "more robots sent to a depot than it has blocks"
        sched = site.scenario.deliveries
        if (sched.initial < UNLIMITED).all():  # every block taken from a depot is on a robot or placed
            arrived = sched.initial.sum() + sched.counts[sched.times <= site.time + 1e-9].sum()
            assert arrived - site.state.depot_stock.sum() == counts["placed"] + counts["in_transit"], "blocks lost or made"
        placed_before, energy_before = placed, energy
    assert site.terminated or site.truncated
