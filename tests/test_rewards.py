import numpy as np
import pytest
import torch

from arl.envs import ConstructionEnv
from arl.envs.codes import EVENT_NAMES, Event
from arl.envs.config import ConfigError
from arl.envs.rewards import (
    collaboration,
    energy_penalty,
    marginal_completion,
    reward_config,
    reward_terms,
    task_completion,
    time_efficiency,
    total_reward,
)

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}
EVENTS = {
    Event.TASKS_COMPLETED: np.array([1.0, 0.0]),
    Event.ELAPSED: np.array([4.0, 4.0]),
    Event.PROGRESS: np.array([0.1, 0.0]),
    Event.TEAM_PROGRESS: np.array([0.1, 0.1]),
    Event.ENERGY: np.array([300.0, 100.0]),
    Event.MARGINAL: np.array([0.25, 0.0]),
}


def test_terms_by_hand():
    assert np.allclose(task_completion(1.5)(EVENTS), [1.5, 0.0])
    assert np.allclose(time_efficiency(0.01)(EVENTS), [-0.04, -0.04])
    assert np.allclose(collaboration(10.0)(EVENTS), [1.0, 1.0])
    assert np.allclose(collaboration(10.0, credit="individual")(EVENTS), [1.0, 0.0])
    assert np.allclose(energy_penalty(0.001)(EVENTS), [-0.3, -0.1])
    assert np.allclose(marginal_completion(2.0)(EVENTS), [0.5, 0.0])


def test_total_works_on_numpy_and_torch_and_credit():
    team = total_reward(reward_terms(PAPER), EVENTS)
    assert np.allclose(team, [1 - 0.04 + 1.0, -0.04 + 1.0])
    solo = total_reward(reward_terms({**PAPER, "collaboration": {"lam": 10.0, "credit": "individual"}}), EVENTS)
    assert np.allclose(solo, [1 - 0.04 + 1.0, -0.04])
    t = total_reward(reward_terms(PAPER), {k: torch.tensor(v) for k, v in EVENTS.items()})
    assert torch.allclose(t, torch.tensor(team))


def test_shipped_default_is_the_paper_reward():
    assert reward_config("hierarchical") == {**PAPER, "collaboration": {"lam": 10.0, "credit": "team"}}


@pytest.mark.parametrize(
    "terms,message",
    [
        ({}, "reward.terms: give at least one term"),
        ({"luck": {}}, "reward.terms.luck: unknown reward term (allowed: task_completion"),
        ({"collaboration": {"lambda": 1}}, "reward.terms.collaboration: bad parameters"),
        ({"collaboration": {"credit": "everyone"}}, "reward.terms.collaboration.credit: 'everyone' not allowed"),
    ],
)
def test_bad_terms(terms, message):
    with pytest.raises(ConfigError) as err:
        reward_terms(terms)
    assert message in str(err.value)


def test_unknown_reward_name():
    with pytest.raises(ConfigError, match=r"reward: 'luck' unknown \(allowed: completion_only"):
        reward_config("luck")


@pytest.mark.parametrize("reward", ["hierarchical", "energy_aware", "marginal_half", {"energy": {"mu": 1.0}}])
def test_pettingzoo_reward_is_the_configured_terms_of_the_events(reward):
    env = ConstructionEnv("site_small", reward=reward)
    terms = reward_terms(reward_config(reward))
    obs, _ = env.reset(seed=0)
    total_tasks = 0.0
    while env.agents:
        actions = {a: int(np.argmax(o["action_mask"])) for a, o in obs.items()}
        obs, rewards, _, _, infos = env.step(actions)
        events = {name: np.array([infos[a][name] for a in env.possible_agents]) for name in EVENT_NAMES}
        expect = total_reward(terms, events)
        assert np.allclose([rewards[a] for a in env.possible_agents], expect, atol=1e-5)
        total_tasks += events[Event.TASKS_COMPLETED].sum()
    assert total_tasks == 12


@pytest.mark.parametrize("overrides,name", [
    ([], "hierarchical"),
    (["reward.terms.collaboration.lam=20"], "hierarchical-modified"),
    (["~reward.terms.task_completion"], "hierarchical-modified"),
    (["reward=hierarchical_individual"], "hierarchical_individual"),
])
def test_a_run_with_changed_reward_terms_does_not_record_the_shipped_name(tmp_path, monkeypatch, overrides, name):
    from arl.cli import _compose, build_job

    monkeypatch.chdir(tmp_path)
    job = build_job("train", _compose(["algo=iql", "env=site_small", "reward=hierarchical", *overrides]), job_num=None)
    assert job.config.reward.name == name and job.output.name == f"iql-site_small-{name}-seed0"
