import numpy as np
import pytest
import torch
from torchrl.envs import EnvBase
from torchrl.envs.utils import check_env_specs

import arl
from arl.envs import ConstructionEnv
from arl.envs.config import load_scenario
from arl.envs.core import EnvCore
from arl.envs.keys import AGENT_ACTION, AGENT_ACTION_MASK, AGENT_OBSERVATION, AGENT_REWARD, GROUP, event_key
from arl.envs.site import EVENT_NAMES
from arl.envs.torchrl_env import episode_seed


@pytest.mark.parametrize("batch_size", [(), (4,)])
def test_check_env_specs(batch_size):
    env = arl.make_env("site_small", batch_size=batch_size)
    env.set_seed(0)
    check_env_specs(env)


def masked_random(td, gen):
    mask = td.get(AGENT_ACTION_MASK)
    scores = torch.rand(mask.shape, generator=gen).masked_fill(~mask, -1.0)
    td.set(AGENT_ACTION, scores.argmax(-1))
    return td


def test_batched_rollout_keys_shapes_and_autoreset():
    env = arl.make_env("site_small", batch_size=(3,))
    env.set_seed(1)
    gen = torch.Generator().manual_seed(0)
    td = env.reset()
    n = env.n_agents
    assert td.get(AGENT_OBSERVATION).shape[:2] == (3, n)
    for name in EVENT_NAMES:
        assert td.get(event_key(name)).shape == (3, n, 1)
    dones = 0
    for _ in range(200):
        td = masked_random(td, gen)
        out, td = env.step_and_maybe_reset(td)
        assert out.get(("next", *AGENT_REWARD)).shape == (3, n, 1)
        assert out.get(("next", GROUP, "done")).shape == (3, n, 1)
        dones += int(out.get(("next", "done")).sum())
    assert dones >= 3


def test_torchrl_matches_pettingzoo_and_is_deterministic():
    def pz_trace(seed, actions):
        env = ConstructionEnv("site_small", faults={"downtime_fraction": 0.1})
        o, _ = env.reset(seed=seed)
        obs = [np.stack([o[a]["observation"] for a in env.possible_agents])]
        for act in actions:
            o, r, *_ = env.step({a: int(act[i]) for i, a in enumerate(env.possible_agents)})
            obs.append(np.stack([o[a]["observation"] for a in env.possible_agents]))
        return obs

    env = arl.make_env("site_small", faults={"downtime_fraction": 0.1})
    env.set_seed(3)
    gen = torch.Generator().manual_seed(7)
    roll = env.rollout(1000, policy=lambda td: masked_random(td, gen), break_when_any_done=True)
    env2 = arl.make_env("site_small", faults={"downtime_fraction": 0.1})
    env2.set_seed(3)
    gen = torch.Generator().manual_seed(7)
    roll2 = env2.rollout(1000, policy=lambda td: masked_random(td, gen), break_when_any_done=True)
    assert torch.equal(roll.get(AGENT_OBSERVATION), roll2.get(AGENT_OBSERVATION))
    assert torch.equal(roll.get(("next", *AGENT_REWARD)), roll2.get(("next", *AGENT_REWARD)))
    actions = roll.get(AGENT_ACTION).numpy()
    pz_obs = pz_trace(episode_seed(3, 0, 0), actions)
    assert np.array_equal(np.stack(pz_obs[:-1]), roll.get(AGENT_OBSERVATION).numpy())
    assert np.array_equal(pz_obs[-1], roll.get(("next", *AGENT_OBSERVATION))[-1].numpy())


def test_failed_robot_does_not_end_episode():
    env = arl.make_env("site_small", faults={"permanent_fraction": 0.34})
    env.set_seed(0)
    gen = torch.Generator().manual_seed(0)
    roll = env.rollout(2000, policy=lambda td: masked_random(td, gen), break_when_any_done=True)
    site = env.sites[0]
    assert (site.state.status == 11).sum() == 1
    done = roll.get(("next", GROUP, "done"))
    assert done[:-1].sum() == 0 and done[-1].all()


def test_bad_batch_size():
    with pytest.raises(ValueError, match="batch_size"):
        arl.make_env("site_small", batch_size=(2, 2))


def test_batched_sub_envs_equal_single_sites():
    """A site stepped in lock-step with others follows exactly the trajectory it has alone."""
    faults = {"downtime_fraction": 0.1, "comm_dropout": 0.2, "sensor_noise": 0.05}
    env = arl.make_env("site_small", batch_size=(4,), faults=faults)
    env.set_seed(5)
    gen = torch.Generator().manual_seed(1)
    td = env.reset()
    obs, actions, live = [td.get(AGENT_OBSERVATION).numpy()], [], []
    for _ in range(60):
        td = masked_random(td, gen)
        actions.append(td.get(AGENT_ACTION).numpy())
        out = env.step(td)
        live.append(~out.get(("next", "done")).numpy().reshape(4))
        obs.append(out.get(("next", *AGENT_OBSERVATION)).numpy())
        td = out.get("next").clone()
    for i in range(4):
        core = EnvCore(load_scenario("site_small", faults=faults))
        single = [core.reset(seed=episode_seed(5, i, 0)).observation]
        for t, act in enumerate(actions):
            single.append(core.step(act[i]).observation)
            if not live[t][i]:
                break
        assert np.array_equal(np.stack(single), np.stack([o[i] for o in obs[: len(single)]]))


@pytest.mark.parametrize("batch_size", [(), (2,)])
def test_env_outputs_carry_every_done_key(batch_size):
    """What makes the env's no-op ``_complete_done`` right: EnvBase's would add nothing."""
    env = arl.make_env("site_small", batch_size=batch_size, reward=None)
    env.set_seed(0)
    for td in (env.reset(), env.rand_step(env.reset())["next"]):
        keys = set(td.keys(True, True))
        EnvBase._complete_done.__func__(type(env), env.full_done_spec, td)
        assert set(td.keys(True, True)) == keys
