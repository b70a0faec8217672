import numpy as np
import pytest
import torch

from arl.envs.config import RewardWeights, load_scenario
from arl.envs.core import EnvCore
from arl.envs.rewards import collaboration, energy_penalty, hierarchical_reward, task_completion, time_efficiency


def test_terms_by_hand():
    assert task_completion(2.0, tau=1.5) == 3.0
    assert time_efficiency(12.0, k=0.01) == pytest.approx(-0.12)
    assert collaboration(0.05, lam=10.0) == pytest.approx(0.5)
    assert energy_penalty(300.0, mu=0.001) == pytest.approx(-0.3)


def test_hierarchical_works_on_numpy_and_torch_and_credit():
    ev = {"tasks_completed": np.array([1.0, 0.0]), "elapsed": np.array([4.0, 4.0]), "progress": np.array([0.1, 0.0]), "team_progress": np.array([0.1, 0.1])}
    team = hierarchical_reward(ev, RewardWeights())
    assert np.allclose(team, [1 - 0.04 + 1.0, -0.04 + 1.0])
    solo = hierarchical_reward(ev, RewardWeights(credit="individual"))
    assert np.allclose(solo, [1 - 0.04 + 1.0, -0.04])
    t = hierarchical_reward({k: torch.tensor(v) for k, v in ev.items()}, RewardWeights())
    assert torch.allclose(t, torch.tensor(team))


def test_env_reward_is_hierarchical_of_events():
    core = EnvCore(load_scenario("site_small"))
    tr = core.reset(0)
    total_tasks = 0.0
    while not (tr.terminated or tr.truncated):
        tr = core.step(tr.action_mask.argmax(1))
        expect = hierarchical_reward(tr.events, core.cfg.reward)
        assert np.allclose(tr.reward, expect, atol=1e-6)
        total_tasks += tr.events["tasks_completed"].sum()
    assert total_tasks == 12
