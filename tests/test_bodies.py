import numpy as np

from arl.envs.config import load_scenario
from arl.envs.site import Site
from arl.envs.store import SiteStore
from arl.envs.structure import load_structure


def test_batched_worlds_step_like_pymunk_itself():
    """RobotWorlds (one compiled loop over the worlds of a store) moves the robots exactly as
    pymunk's own Python API does, also after a robot left the world and the body order changed."""
    cfg = load_scenario("site_small")
    store = SiteStore(cfg, load_structure(cfg.structure), 2)
    sites = [Site(cfg, store=store, row=b) for b in range(2)]
    reference = Site(cfg)  # its own store, stepped through pymunk's Python API
    for s in (*sites, reference):
        s.reset(5)
        s._freeze(1)
    rng = np.random.default_rng(0)
    order = np.array([1, 0])
    for step in range(200):
        cmd = rng.uniform(-1.5, 1.5, size=(2, cfg.n_robots, 2))
        h = np.array([0.05, 0.05 if step % 3 else 0.02])
        store.worlds.step(order, 1 + step % 2, h, cmd, store.pos, store.vel)
        for r, body in enumerate(reference.bodies):
            if r != 1:
                body.velocity = tuple(cmd[1, r])
        reference.space.step(float(h[1]))
        live = [r for r in range(cfg.n_robots) if r != 1]
        assert np.array_equal(store.pos[1, live], [tuple(reference.bodies[r].position) for r in live])
        assert np.array_equal(store.vel[1, live], [tuple(reference.bodies[r].velocity) for r in live])
    assert not np.array_equal(store.pos[0], store.pos[1])  # site 0 stepped every other substep only
    assert tuple(sites[1].space.static_body.velocity) == (0.0, 0.0)
