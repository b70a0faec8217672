from pathlib import Path

import pytest
import torch
import yaml
from torchrl.envs import Transform
from torchrl.envs.utils import check_env_specs

import arl
from arl.envs import rewards
from arl.envs.config import ConfigError
from arl.envs.keys import AGENT_ACTION, AGENT_ACTION_MASK, AGENT_REWARD, event_key, reward_term_key
from arl.transforms import RewardTerm, RewardTerms, with_reward

REWARD_DIR = Path(__file__).resolve().parent.parent / "configs" / "reward"
PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}


def rollout(terms, steps=25, batch_size=()):
    env = with_reward(arl.make_env("site_small", batch_size=batch_size, reward=None), terms)
    env.set_seed(0)
    return env, env.rollout(steps)


@pytest.mark.parametrize("batch_size", [(), (3,)])
def test_check_env_specs_on_transformed_env(batch_size):
    env = with_reward(arl.make_env("site_small", batch_size=batch_size, reward=None), {**PAPER, "energy": {"mu": 1e-4}})
    env.set_seed(0)
    check_env_specs(env)


def test_terms_by_hand_and_recorded_separately():
    _, td = rollout({**PAPER, "energy": {"mu": 2e-4}})
    nxt = td["next"]
    ev = lambda n: nxt[event_key(n)]  # noqa: E731
    terms = {
        "task_completion": ev("tasks_completed") * 1.0,
        "time_efficiency": -0.01 * ev("elapsed"),
        "collaboration": 10.0 * ev("team_progress"),
        "energy": -2e-4 * ev("energy"),
    }
    for name, value in terms.items():
        assert torch.allclose(nxt[reward_term_key(name)], value)
    assert torch.allclose(nxt[AGENT_REWARD], sum(terms.values()), atol=1e-6)
    assert nxt[reward_term_key("task_completion")].sum() > 0
    assert td[reward_term_key("collaboration")].shape == td[event_key("team_progress")].shape


def test_individual_credit_uses_own_progress():
    _, td = rollout({"collaboration": {"lam": 5.0, "credit": "individual"}})
    nxt = td["next"]
    assert torch.allclose(nxt[AGENT_REWARD], 5.0 * nxt[event_key("progress")])


def first_legal(td):
    td.set(AGENT_ACTION, td.get(AGENT_ACTION_MASK).int().argmax(-1))
    return td


def test_make_env_reward_is_the_named_config():
    bare = arl.make_env("site_small", reward=None)
    bare.set_seed(0)
    raw = bare.rollout(40, policy=first_legal)
    assert raw["next", *AGENT_REWARD].abs().sum() == 0  # the simulator itself computes no reward
    shipped = arl.make_env("site_small")  # default: reward="hierarchical"
    shipped.set_seed(0)
    explicit = with_reward(arl.make_env("site_small", reward=None), PAPER)
    explicit.set_seed(0)
    a = shipped.rollout(40, policy=first_legal)
    b = explicit.rollout(40, policy=first_legal)
    assert torch.equal(a["next", *AGENT_REWARD], b["next", *AGENT_REWARD])
    assert b["next", *AGENT_REWARD].abs().sum() > 0


@pytest.mark.parametrize("path", sorted(REWARD_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_reward_config_builds(path):
    cfg = yaml.safe_load(path.read_text())
    assert cfg["name"] == path.stem
    env, td = rollout(cfg["terms"], steps=3)
    for name in cfg["terms"]:
        assert reward_term_key(name) in td["next"].keys(include_nested=True)


def test_bad_terms():
    with pytest.raises(ConfigError, match=r"reward.terms.luck: unknown reward term \(allowed: task_completion"):
        with_reward(arl.make_env("site_small", reward=None), {"luck": {}})
    with pytest.raises(ConfigError, match="reward.terms.collaboration: bad parameters"):
        with_reward(arl.make_env("site_small", reward=None), {"collaboration": {"lambda": 1}})
    with pytest.raises(ConfigError, match="credit"):
        arl.make_env("site_small", reward={"collaboration": {"credit": "everyone"}})
    assert repr(RewardTerm(rewards.task_completion(2.0))) == "RewardTerm(task_completion: tasks_completed x 2.0)"
    assert RewardTerm(rewards.time_efficiency()).weight == -0.01 and RewardTerm(rewards.energy_penalty()).weight == -1e-4


def test_team_reward_is_the_mean_over_robots():
    env = with_reward(arl.make_env("site_small", batch_size=(2,), reward=None), PAPER, team=True)
    env.set_seed(0)
    check_env_specs(env)
    td = env.rollout(10)
    assert torch.allclose(td["next", "reward"], td["next", *AGENT_REWARD].mean(-2))


def test_reward_terms_hand_the_step_input_on_uncopied():
    env = with_reward(arl.make_env("site_small", reward=None), PAPER, team=True)
    td = env.reset()
    assert env.transform.inv(td) is td
    with pytest.raises(TypeError, match="RewardTerms: holds transforms without inverse only"):
        RewardTerms(Transform(in_keys_inv=["x"], out_keys_inv=["x"])).inv(td)
