"""Multi-step targets (algos/returns.py): hand-made windows with known sums, and the value learners'
transitions built from them."""

import pytest
import torch

from arl.algos.iql import IQL
from arl.algos.learner import EnvDims
from arl.algos.qmix import Mixer
from arl.algos.returns import multi_step
from arl.envs.config import ConfigError, load_scenario
from arl.envs.keys import AGENT_ACTION_MASK, AGENT_OBSERVATION, AGENT_REWARD, AGENT_TERMINATED, REWARD, STATE
from arl.envs.rewards import reward_config
from arl.envs.torchrl_env import ConstructionTorchEnv
from arl.registry import algorithm_config
from arl.transforms import with_reward


def window(*rows):
    """One site's window of steps as (1, steps) tensors."""
    return [torch.tensor([row]) for row in rows]


def test_epoch_targets_sum_n_steps_and_stop_at_the_episode_and_window_end():
    reward, exponent = window([1.0, 2, 3, 4, 5], [1.0, 1, 1, 1, 1])
    done, boundary = window([False, False, True, False, False], [True] * 5)
    target = multi_step(reward, exponent, done, boundary, n=2, gamma=0.5)
    assert target.reward.tolist() == [[1 + 0.5 * 2, 2 + 0.5 * 3, 3, 4 + 0.5 * 5, 5]]
    assert target.exponent.tolist() == [[2, 2, 1, 2, 1]]
    assert target.last.tolist() == [[1, 2, 2, 4, 4]]
    one = multi_step(reward, exponent, done, boundary, n=1, gamma=0.5)
    assert torch.equal(one.reward, reward) and torch.equal(one.exponent, exponent)
    assert one.last.tolist() == [[0, 1, 2, 3, 4]]


def test_decision_targets_run_to_the_next_decision_with_each_steps_seconds():
    reward, seconds = window([1.0, 2, 3, 4, 5], [1.0, 2, 0.5, 1, 1])
    done, decision = window([False] * 5, [False, False, True, False, True])  # the next state of step 2 is a decision
    target = multi_step(reward, seconds, done, decision, n=1, gamma=0.5)
    assert target.last.tolist() == [[2, 2, 2, 4, 4]]
    assert target.exponent.tolist() == [[3.5, 2.5, 0.5, 2, 1]]
    assert torch.allclose(target.reward, torch.tensor([[1 + 0.5 * 2 + 0.5**3 * 3, 2 + 0.5**2 * 3, 3, 4 + 0.5 * 5, 5]]))
    two = multi_step(reward, seconds, done, decision, n=2, gamma=0.5)
    assert two.last.tolist() == [[4, 4, 4, 4, 4]]  # the second decision after steps 0-2 is after step 4
    with pytest.raises(ValueError, match="n must be at least 1"):
        multi_step(reward, seconds, done, decision, n=0, gamma=0.5)


def test_targets_keep_the_shape_of_per_robot_entries():
    reward = torch.rand(3, 7, 4, 1)
    done = torch.zeros_like(reward, dtype=torch.bool)
    boundary = torch.rand(3, 7, 4, 1) < 0.3
    target = multi_step(reward, torch.ones_like(reward), done, boundary, n=1, gamma=0.9)
    assert target.reward.shape == target.exponent.shape == target.last.shape == reward.shape
    stops = boundary | (torch.arange(7).reshape(1, 7, 1, 1) == 6)
    for s, t, a in torch.cartesian_prod(torch.arange(3), torch.arange(7), torch.arange(4)).tolist():
        j = target.last[s, t, a, 0].item()
        assert stops[s, j, a, 0] and not stops[s, t:j, a, 0].any()
        assert target.exponent[s, t, a, 0].item() == j - t + 1


def env_and_dims(team: bool):
    base = ConstructionTorchEnv(load_scenario("site10x100"), batch_size=(2,))
    env = with_reward(base, reward_config("hierarchical"), team=team)
    env.set_seed(1)
    return env, EnvDims.of(base.core, env.full_action_spec_unbatched)


def learner(name, dims, **params):
    cfg = algorithm_config(name, {"batch_size": 16, "gamma": 0.9, **params})
    return (Mixer if name in ("vdn", "qmix") else IQL)(cfg, dims)


def test_a_robots_decision_target_bootstraps_on_its_own_next_decision():
    env, dims = env_and_dims(team=False)
    algo = learner("iql", dims, n_step_unit="decision")
    data = env.rollout(40, algo.collect_policy, break_when_any_done=False)
    original = data.clone()
    out = algo.with_multi_step(data)
    assert (data == original).all()  # the collected frames (logged after observe) are left as they were
    chooses = data["next", *AGENT_ACTION_MASK].sum(-1) > 1  # (sites, steps, robots)
    assert chooses.float().mean() < 0.5  # most steps of a robot are forced continues
    obs, next_obs = data["next", *AGENT_OBSERVATION], out["next", *AGENT_OBSERVATION]
    reward, exponent = data["next", *AGENT_REWARD][..., 0], out["next", "agents", "discount_exponent"][..., 0]
    for s in range(2):
        for a in range(dims.n_agents):
            for t in range(40):
                j = t + int(exponent[s, t, a]) - 1
                assert chooses[s, j, a] or j == 39
                assert not chooses[s, t:j, a].any()
                assert torch.equal(next_obs[s, t, a], obs[s, j, a])
                expected = sum(0.9**k * reward[s, t + k, a] for k in range(j - t + 1))
                assert torch.isclose(out["next", *AGENT_REWARD][s, t, a, 0], expected)
    flat = out.reshape(-1)
    next_value = torch.rand(flat["next", *AGENT_REWARD].shape)
    estimate = algo.loss.value_estimator.value_estimate(flat.clone(), next_value=next_value)
    alive = (~flat["next", *AGENT_TERMINATED]).float()
    assert torch.allclose(estimate, flat["next", *AGENT_REWARD] + 0.9 ** flat["next", "agents", "discount_exponent"] * alive * next_value)
    algo.observe(data)
    assert len(algo.buffer) == data.numel() and set(algo.update()) >= {"train/loss"}


def test_a_mixers_epoch_target_takes_the_team_reward_and_the_state_n_epochs_ahead():
    env, dims = env_and_dims(team=True)
    algo = learner("qmix", dims, n_step=3)
    data = env.rollout(12, algo.collect_policy, break_when_any_done=False)
    out = algo.with_multi_step(data)
    reward = data["next", REWARD]
    assert torch.allclose(out["next", REWARD][:, 0], reward[:, 0] + 0.9 * reward[:, 1] + 0.81 * reward[:, 2])
    assert torch.equal(out["next", STATE][:, 0], data["next", STATE][:, 2])
    assert torch.equal(out["next", *AGENT_OBSERVATION][:, 0], data["next", *AGENT_OBSERVATION][:, 2])
    assert out["next", "discount_exponent"][:, :10].eq(3).all() and out["next", "discount_exponent"][:, -1].eq(1).all()
    algo.observe(data)
    assert set(algo.update()) >= {"train/loss"}
    with pytest.raises(ConfigError, match="algo.n_step_unit: 'decision' counts each robot's own decisions"):
        learner("vdn", dims, n_step_unit="decision")


def test_one_epoch_stores_the_collected_transitions_unchanged():
    env, dims = env_and_dims(team=False)
    algo = learner("iql", dims)
    assert not algo.multi_step
    data = env.rollout(6, algo.collect_policy, break_when_any_done=False)
    algo.observe(data)
    assert (algo.buffer[:].exclude("index") == data.reshape(-1)).all()


def test_training_with_decision_targets_runs_from_config(tmp_path):
    from arl.cli import main

    assert main(["train", "algo=iql_shared", "algo.n_step_unit=decision", "algo.n_step=2", "env=site_small",
                 "train.n_envs=2", "train.steps_per_env=8", "train.iterations=2", "train.eval_every=2",
                 "train.eval_episodes=1", "train.progress=false", "logger.wandb.mode=disabled", f"output={tmp_path}"]) == 0
    assert (tmp_path / "checkpoints" / "best.pt").exists()
