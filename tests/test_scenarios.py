"""Scenario distributions and the env that draws a scenario at every reset (issue 10 §5)."""

import numpy as np
import pytest
import torch

from arl.envs.config import ConfigError, load_scenario
from arl.envs.core import BatchCore, MixtureCore
from arl.envs.generators import parse_spec
from arl.envs.scenarios import TRAIN_SEEDS, distribution_from_dict, load_scenario_distribution
from arl.envs.torchrl_env import ConstructionTorchEnv

OBS = {"use_classes": True, "use_deliveries": True}
LIKE = load_scenario("site10x100", obs=OBS, decision={"n_candidates": 6})


def test_draws_are_valid_varied_reproducible_and_keep_to_the_training_seeds():
    dist = load_scenario_distribution("generalist")
    draws = [dist.sample(np.random.default_rng(i), like=LIKE) for i in range(40)]
    again = [dist.sample(np.random.default_rng(i), like=LIKE) for i in range(40)]
    assert [d.structure for d in draws] == [d.structure for d in again]
    assert len({d.structure.split("/")[0] for d in draws}) >= 5  # structure families
    assert {d.site.depot_supply for d in draws} == {"all", "nearest", "typed"}
    assert {d.site.n_depots for d in draws} == {2, 3, 4}
    assert any(d.fleet.n_heavy for d in draws) and any(d.deliveries.initial < 1 for d in draws)
    for d in draws:
        seed = parse_spec(d.structure)[1]["seed"]
        assert TRAIN_SEEDS[0] <= seed < TRAIN_SEEDS[1] and TRAIN_SEEDS[0] <= d.deliveries.seed
        assert d.n_robots == 10 and d.obs.use_classes and d.obs.use_deliveries and d.decision.n_candidates == 6
        BatchCore(d)  # lays out: every drawn structure is buildable there


def test_bad_distributions_name_the_field():
    base = {"name": "x", "env": "site10x100", "structures": "train"}
    with pytest.raises(ConfigError, match=r"variants\[0\].obs: not allowed"):
        distribution_from_dict({**base, "variants": [{"obs": {"use_local": False}}]}, "d")
    with pytest.raises(ConfigError, match="choose.decision.n_candidates: not allowed"):
        distribution_from_dict({**base, "choose": {"decision.n_candidates": [4, 8]}}, "d")
    with pytest.raises(ConfigError, match=r"variants\[0\] with site.n_depots=0"):
        distribution_from_dict({**base, "choose": {"site.n_depots": [2, 0]}}, "d")
    with pytest.raises(ConfigError, match="must be a mapping with 'name', 'env', 'structures'"):
        distribution_from_dict({"name": "x"}, "d")
    with pytest.raises(ConfigError, match="train.scenarios: 'nope' not found"):
        load_scenario_distribution("nope")
    teams = distribution_from_dict({**base, "choose": {"n_robots": [10, 12]}}, "d")
    assert teams.team_sizes == {10, 12}
    with pytest.raises(ConfigError, match=r"draws teams of \[10, 12\] robots, the agents are built for 10"):
        MixtureCore(load_scenario("site10x100"), teams)


def test_mixture_core_draws_each_sites_scenario_from_its_episode_seed():
    cfg = load_scenario("site10x100", obs=OBS)
    dist = load_scenario_distribution("generalist")
    core = MixtureCore(cfg, dist, n_sites=3)
    tr = core.reset([0, 1, 2], [11, 12, 13])
    assert tr.observation.shape == (3, 10, core.obs_size) and tr.state.shape == (3, core.state_size)
    names = [s.structure.name for s in core.sites]
    assert len(set(names)) == 3
    one = BatchCore(dist.sample(np.random.default_rng(12), like=cfg))
    ref = one.reset([0], [12])
    assert core.sites[1].structure.name == one.sites[0].structure.name
    assert np.array_equal(tr.observation[1], ref.observation[0]) and np.array_equal(tr.action_mask[1], ref.action_mask[0])
    rng = np.random.default_rng(0)
    for _ in range(5):
        acts = np.where(tr.action_mask, rng.random(tr.action_mask.shape), -1).argmax(-1)
        tr = core.step([0, 1, 2], acts)
        ref = one.step([0], acts[1:2])
        assert np.array_equal(tr.observation[1], ref.observation[0])
    core.reset([1], [99])
    assert core.sites[1].structure.name != names[1] and core.sites[0].structure.name == names[0]


def test_torchrl_env_over_a_distribution_passes_check_env_specs_and_resets_into_new_scenarios():
    from torchrl.envs.utils import check_env_specs

    env = ConstructionTorchEnv(load_scenario("site10x100", obs=OBS), batch_size=(2,),
                               scenarios=load_scenario_distribution("generalist"))
    check_env_specs(env)
    env.set_seed(3)
    env.reset()
    first = [s.structure.name for s in env.sites]
    env.reset()
    assert [s.structure.name for s in env.sites] != first
    env.set_seed(3)
    env.reset()
    assert [s.structure.name for s in env.sites] == first
    td = env.rand_action(env.reset())
    assert env.step(td)["next", "agents", "observation"].dtype == torch.float32


def test_training_over_a_distribution_selects_on_validation_scenarios_and_evaluates_anywhere(tmp_path):
    from arl.cli import main

    run = tmp_path / "run"
    assert main(["train", "algo=iql", "env=site10x100", "train.scenarios=generalist", "env.obs.use_classes=true",
                 "env.obs.use_deliveries=true", "train.n_envs=2", "train.steps_per_env=8", "train.iterations=2",
                 "train.eval_every=2", "train.eval_episodes=1", "train.eval_scenarios=2", "train.progress=false",
                 "logger.wandb.mode=disabled", f"output={run}"]) == 0
    score = np.loadtxt(run / "logs" / "scalars" / "eval" / "tct_censored_normalized.csv", delimiter=",", ndmin=2)
    assert np.isfinite(score[:, 1]).all() and (score[:, 1] >= 1.0).all()
    out = tmp_path / "eval"  # the checkpoint's observation settings apply without being given again
    assert main(["benchmark", "algos=[iql]", "env=site10x100", "structure=pyramid7", f"checkpoint={run}/checkpoints/best.pt",
                 "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    assert (out / "metrics.json").exists()
