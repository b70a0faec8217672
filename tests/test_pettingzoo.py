import numpy as np
from pettingzoo.test import parallel_api_test, parallel_seed_test

from arl.envs import ConstructionEnv


def test_parallel_api():
    parallel_api_test(ConstructionEnv("site_small"), num_cycles=300)


def test_parallel_seed():
    parallel_seed_test(lambda: ConstructionEnv("site_small", faults={"sensor_noise": 0.05}), num_cycles=300)


def test_spaces_cached_and_state():
    env = ConstructionEnv("site_small")
    a = env.possible_agents[0]
    assert env.observation_space(a) is env.observation_space(a)
    assert env.action_space(a) is env.action_space(a)
    obs, infos = env.reset(seed=0)
    assert obs[a]["observation"].shape == env.observation_space(a)["observation"].shape
    assert obs[a]["action_mask"].dtype == np.int8
    assert env.state().shape == env.state_space.shape
    assert set(infos[a]) >= {"tasks_completed", "elapsed", "progress", "team_progress", "energy", "conflicts"}


def test_render_rgb_array():
    env = ConstructionEnv("site_small", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert ConstructionEnv("site_small").render() is None


def test_episode_metrics_in_final_infos_and_all_agents_finish_together():
    env = ConstructionEnv("site_small", faults={"downtime_fraction": 0.2})
    obs, _ = env.reset(seed=4)
    rng = np.random.default_rng(0)
    while env.agents:
        acts = {a: env.action_space(a).sample(mask=obs[a]["action_mask"]) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(acts)
    a = env.possible_agents[0]
    assert all(term.values()) or all(trunc.values())
    assert "episode" in infos[a] and infos[a]["episode"]["blocks_total"] == 12
