"""Demonstrations during training (arl/demonstration.py) and the large-margin loss on them."""

import numpy as np
import pytest
import torch
from torchrl.envs.utils import step_mdp

from arl.algos.iql import IQLConfig, large_margin_loss
from arl.cli import validate_command_line
from arl.envs.config import ConfigError, load_scenario
from arl.envs.core import EnvCore
from arl.envs.scenarios import load_scenario_distribution
from arl.envs.keys import AGENT_ACTION, AGENT_ACTION_MASK, AGENT_DEMONSTRATED, AGENT_OBSERVATION, AGENT_PRESENT
from arl.evaluation import run_episode
from arl.registry import algorithm_config, make_policy
from arl.train import Trainer, TrainConfig, TrainingError, read_checkpoint

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}
FAULTY = load_scenario("site_small", faults={"comm_dropout": 0.3})  # the demonstrators draw from their own RNG


def trainer(run_dir, site=FAULTY, demonstrator="lookahead", n_envs=3, demo_sites=1, demo_frames=0, iterations=2,
            demo_scenarios="all", demo_robots="all", **algo):
    cfg = IQLConfig(eps_frames=500, batch_size=32, updates_per_batch=2, num_cells=32, **algo)
    train = TrainConfig(n_envs=n_envs, steps_per_env=8, iterations=iterations, eval_every=iterations, eval_episodes=1,
                        checkpoint_every=1, progress=False, demonstrator=demonstrator, demo_sites=demo_sites,
                        demo_frames=demo_frames, demo_scenarios=demo_scenarios, demo_robots=demo_robots)
    return Trainer(site, "iql", cfg, PAPER, train, run_dir, loggers=[])


def assert_site0_plays_the_harness_episode(env, policy, td, cfg, method):
    """Play site 0's episode under way with the demonstrated ``policy``: every step flags exactly
    site 0's robots (its present slots on a padded env), and its actions and outcome are those of
    ``method`` in the harness episode of its seed on ``cfg``, the scenario the site plays."""
    site, seed = env.base_env.sites[0], env.base_env.running_seed(0)
    actions = []
    while True:
        td = env.step(policy(td))
        flags = td[AGENT_DEMONSTRATED]
        assert flags[0, :site.n].all() and not flags[0, site.n:].any() and not flags[1:].any()
        if env.base_env.padded:
            assert torch.equal(flags[0], td[AGENT_PRESENT][0, :, 0])
        actions.append(td[AGENT_ACTION][0, :site.n].tolist())
        if td["next", "done"][0].item():
            break
        td = step_mdp(td)
    seen = []
    row = run_episode(EnvCore(cfg), make_policy(method), seed, on_decision=lambda ctx, a: seen.append(a.tolist()))
    played = site.episode_metrics()
    assert actions == seen
    assert (played["tct"], played["energy"]) == (row["tct"], row["energy"])


@pytest.mark.parametrize("method", ["lookahead", "cbba", "ptq"])
def test_a_demonstrated_site_plays_the_harness_episode_of_its_seed(tmp_path, method):
    t = trainer(tmp_path, demonstrator=method, n_envs=2, demo_sites=1)
    assert_site0_plays_the_harness_episode(t.env, t.collect_policy, t.env.reset(), FAULTY, method)


def test_heavy_only_demonstrations_play_the_harness_episode_where_a_fleet_has_heavy_carriers(tmp_path):
    heavy = load_scenario("site_small", fleet={"n_heavy": 1}, faults={"comm_dropout": 0.3})
    t = trainer(tmp_path, site=heavy, n_envs=2, demo_scenarios="heavy")
    assert_site0_plays_the_harness_episode(t.env, t.collect_policy, t.env.reset(), heavy, "lookahead")


@pytest.mark.parametrize("field", ["demo_scenarios", "demo_robots"])
def test_a_run_does_not_resume_with_other_demonstrated_scenarios_or_robots(tmp_path, field):
    heavy = load_scenario("site_small", fleet={"n_heavy": 1})
    trainer(tmp_path, site=heavy, iterations=1).train()
    with pytest.raises(TrainingError, match=rf"train.{field} differs from this run's \('all', not 'heavy'\)"):
        trainer(tmp_path, site=heavy, **{field: "heavy"}).load(tmp_path / "checkpoints" / "last.pt")


def test_heavy_carrier_demonstrations_replace_only_the_heavy_carriers_actions(tmp_path):
    heavy = load_scenario("site_small", fleet={"n_heavy": 2})
    carriers = torch.tensor([False] * (heavy.n_robots - 2) + [True, True])
    everyone = trainer(tmp_path / "all", site=heavy, n_envs=2)
    t = trainer(tmp_path / "heavy", site=heavy, n_envs=2, demo_robots="heavy")
    policy, env = t.collect_policy, t.env
    td, first = env.reset(), everyone.env.reset()
    overruled = 0  # steps where the demonstrator's choice for a heavy carrier is not the learner's
    for step in range(6):
        torch.manual_seed(step)
        mine = policy(td.clone())
        torch.manual_seed(step)
        learner = policy.policy(td.clone())[AGENT_ACTION]
        if step == 0:  # the same first state as a run that demonstrates every robot: the same demonstrator choices
            assert torch.equal(td[AGENT_OBSERVATION], first[AGENT_OBSERVATION])
            torch.manual_seed(step)
            assert torch.equal(mine[AGENT_ACTION][0, carriers], everyone.collect_policy(first)[AGENT_ACTION][0, carriers])
        assert torch.equal(mine[AGENT_DEMONSTRATED][0], carriers) and not mine[AGENT_DEMONSTRATED][1].any()
        assert torch.equal(mine[AGENT_ACTION][0, ~carriers], learner[0, ~carriers])
        assert torch.equal(mine[AGENT_ACTION][1], learner[1])
        overruled += not torch.equal(mine[AGENT_ACTION][0, carriers], learner[0, carriers])
        td = step_mdp(env.step(mine))
    assert overruled


@pytest.mark.parametrize("demo_scenarios, demo_robots", [("heavy", "all"), ("all", "heavy")])
def test_heavy_only_demonstrations_follow_each_drawn_scenario(tmp_path, demo_scenarios, demo_robots):
    cfg = IQLConfig(eps_frames=500, batch_size=32, updates_per_batch=1, num_cells=32)
    train = TrainConfig(n_envs=1, steps_per_env=8, iterations=1, eval_episodes=1, progress=False, seed=0,
                        scenarios="generalist", demonstrator="lookahead", demo_sites=1, demo_scenarios=demo_scenarios,
                        demo_robots=demo_robots)
    t = Trainer(load_scenario("site10x100"), "iql", cfg, PAPER, train, tmp_path, loggers=[])
    env, policy = t.env, t.collect_policy
    td, seen = env.reset(), []
    while True:  # new episodes of the one site, each drawing its scenario
        assert len(seen) < 40
        td = env.reset(td.set("_reset", torch.ones(1, 1, dtype=torch.bool))) if seen else td
        site = env.base_env.sites[0]
        seen.append(site.cfg.fleet.n_heavy > 0)
        if seen.count(True) >= 2 and seen[-2:] == [False, True]:
            break
        if seen[-1]:
            td = policy(td)
            carriers = torch.from_numpy(site.scenario.heavy_carriers)
            assert torch.equal(td[AGENT_DEMONSTRATED][0], carriers if demo_robots == "heavy" else torch.ones_like(carriers))
            assert policy._seeds[0] == env.base_env.running_seed(0)  # reset for this episode
        else:
            for _ in range(3):  # the learner acts: its own exploring actions, nothing flagged
                torch.manual_seed(len(seen))
                mine = policy(td.clone())
                torch.manual_seed(len(seen))
                assert torch.equal(mine[AGENT_ACTION], policy.policy(td.clone())[AGENT_ACTION])
                assert not mine[AGENT_DEMONSTRATED].any()
                td = step_mdp(env.step(mine))
    if demo_robots == "all":  # a heavy episode after one the learner played: demonstrated from its first decision, as the harness plays it
        assert_site0_plays_the_harness_episode(env, policy, td, site.cfg, "lookahead")


def test_on_a_padded_env_the_demonstrator_plays_the_drawn_team_and_flags_only_its_robots(tmp_path):
    site = load_scenario("site10x100")
    cfg = algorithm_config("iql_shared", {"eps_frames": 500, "batch_size": 32, "num_cells": 32})
    for seed in range(10):  # a training seed whose first episode draws a team smaller than the env's slots
        train = TrainConfig(n_envs=1, steps_per_env=8, iterations=1, eval_episodes=1, progress=False, seed=seed,
                            scenarios="generalist_teams", demonstrator="lookahead", demo_sites=1)
        t = Trainer(site, "iql_shared", cfg, PAPER, train, tmp_path / str(seed), loggers=[])
        env = t.env
        td = env.reset()
        if env.base_env.sites[0].n < env.base_env.core.n_robots:
            break
    n, episode = env.base_env.sites[0].n, env.base_env.running_seed(0)
    assert n < env.base_env.core.n_robots and td[AGENT_PRESENT][0, n:].sum() == 0
    drawn = load_scenario_distribution("generalist_teams").sample(np.random.default_rng(episode), like=site)
    assert_site0_plays_the_harness_episode(env, t.collect_policy, td, drawn, "lookahead")


def test_on_a_padded_env_the_flags_follow_each_episodes_team(tmp_path):
    cfg = algorithm_config("iql_shared", {"eps_frames": 500, "batch_size": 32, "num_cells": 32, "updates_per_batch": 1})
    train = TrainConfig(n_envs=1, steps_per_env=250, iterations=2, eval_every=1000, checkpoint_every=1000, eval_episodes=1,
                        eval_scenarios=1, progress=False, scenarios="generalist_teams", demonstrator="lookahead",
                        demo_sites=1)
    t = Trainer(load_scenario("site10x100"), "iql_shared", cfg, PAPER, train, tmp_path, loggers=[])
    t.train()
    frames = t.algo.buffer[:]
    flags, present = frames[AGENT_DEMONSTRATED], frames[AGENT_PRESENT][..., 0]
    assert torch.equal(flags, present)
    assert len(present.sum(-1).unique()) >= 2  # the run crossed a reset to a team of another size


def test_demonstrations_stop_after_demo_frames_and_flag_only_their_frames(tmp_path):
    t = trainer(tmp_path, demo_sites=2, demo_frames=24, iterations=3)  # 24 frames per iteration: the first one only
    t.train()
    assert not t.collect_policy.active
    flags = t.algo.buffer[:][AGENT_DEMONSTRATED]
    assert flags.shape == (72, FAULTY.n_robots)
    assert int(flags.all(-1).sum()) == 2 * 8 and not (flags.any(-1) & ~flags.all(-1)).any()


def test_resumed_demonstrated_run_equals_uninterrupted(tmp_path):
    runs = {}
    for name, iterations in (("full", 4), ("part", 2)):  # demonstrations in the first of 4 iterations only
        runs[name] = trainer(tmp_path / name, iterations=iterations, demo_frames=24, demo_weight=1.0)
        runs[name].train()
    resumed = trainer(tmp_path / "part", iterations=4, demo_frames=24, demo_weight=1.0)
    resumed.load(tmp_path / "part" / "checkpoints" / "last.pt")
    resumed.train()  # resumed past demo_frames: it must not demonstrate again
    for k, v in runs["full"].algo.loss.state_dict().items():
        assert torch.equal(v, resumed.algo.loss.state_dict()[k]), k
    assert torch.equal(runs["full"].algo.buffer[:][AGENT_DEMONSTRATED], resumed.algo.buffer[:][AGENT_DEMONSTRATED])


def test_a_run_saved_before_the_demonstration_fields_still_resumes(tmp_path):
    trainer(tmp_path, demonstrator=None).train()
    path = tmp_path / "checkpoints" / "last.pt"
    blob = torch.load(path, weights_only=False)
    for key in ("demonstrator", "demo_sites", "demo_frames", "demo_scenarios", "demo_robots"):
        del blob["meta"]["train_cfg"][key]
    for key in ("demo_weight", "demo_margin"):
        del blob["meta"]["algo_cfg"][key]
    torch.save(blob, path)
    resumed = trainer(tmp_path, demonstrator=None, iterations=3)
    resumed.load(path)
    assert resumed.train().iteration == 3


def test_large_margin_loss_by_hand():
    values = torch.tensor([[1.0, 2.0, 0.0, 9.0], [1.0, 2.0, 0.0, 9.0], [5.0, 0.0, 0.0, 0.0]])
    mask = torch.tensor([[True, True, True, False]] * 3)  # the 9 is illegal
    action = torch.tensor([0, 1, 0])
    every = torch.tensor([True, True, True])
    # row 0: max(1, 2.5, 0.5) - 1 = 1.5; row 1: max(1.5, 2, 0.5) - 2 = 0; row 2: leads by more than the margin: 0
    assert large_margin_loss(values, mask, action, every, 0.5).item() == pytest.approx(1.5 / 3)
    assert large_margin_loss(values, mask, action, torch.tensor([False, True, True]), 0.5).item() == 0.0
    assert large_margin_loss(values, mask, action, torch.tensor([False] * 3), 0.5).item() == 0.0


def agreement(t, frames):
    """Share of the frames' demonstrated decisions whose greedy action is the demonstrator's."""
    mask = frames[AGENT_ACTION_MASK]
    chosen = frames[AGENT_DEMONSTRATED] & (mask.sum(-1) > 1)
    with torch.no_grad():
        values = t.algo.qnet.module(frames[AGENT_OBSERVATION]).masked_fill(~mask, -torch.inf)
    return float((values.argmax(-1) == frames[AGENT_ACTION])[chosen].float().mean())


def test_the_margin_loss_teaches_the_demonstrators_choices(tmp_path):
    shares = {}
    for weight in (0.0, 10.0):  # the TD loss alone learns values, not the demonstrator's ranking
        t = trainer(tmp_path / str(weight), demonstrator="ptq", n_envs=2, demo_sites=2, iterations=1, demo_weight=weight, lr=3e-3)
        t.train()
        for _ in range(40):
            t.algo.update()
        shares[weight] = agreement(t, t.algo.buffer[:])
    assert shares[10.0] >= 0.95 and shares[0.0] < 0.8


def test_bad_demonstration_settings_are_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"train.demonstrator: 'iql' not allowed \(allowed: random, greedy, ptq"):
        validate_command_line("train", ["algo=iql", "env=site_small", "train.demonstrator=iql"], False)
    with pytest.raises(ConfigError, match=r"train.demo_scenarios: 'light' not allowed \(allowed: all, heavy\)"):
        validate_command_line("train", ["algo=iql", "env=site_small", "train.demo_scenarios=light"], False)
    with pytest.raises(ConfigError, match=r"train.demo_sites: must be at most train.n_envs \(3\), got 4"):
        trainer(tmp_path, demo_sites=4)
    with pytest.raises(ConfigError, match=r"train.demo_scenarios: heavy demonstrates only fleets with heavy carriers"):
        trainer(tmp_path, demo_scenarios="heavy")  # FAULTY has none
    with pytest.raises(ConfigError, match=r"train.demo_robots: heavy demonstrates only fleets with heavy carriers"):
        trainer(tmp_path, demo_robots="heavy")
    with pytest.raises(ConfigError, match=r"train.demo_robots: 'light' not allowed \(allowed: all, heavy\)"):
        validate_command_line("train", ["algo=iql", "env=site_small", "train.demo_robots=light"], False)
    with pytest.raises(ConfigError, match=r"algo.demo_weight: 1 needs demonstrations \(set train.demonstrator\)"):
        trainer(tmp_path, demonstrator=None, demo_weight=1.0)


def test_cli_trains_with_a_demonstrator(tmp_path):
    from test_train import CLI_TINY, arl

    res = arl("train", *CLI_TINY, "train.iterations=2", "train.demonstrator=lookahead", "algo.demo_weight=1.0", f"output={tmp_path}")
    assert res.returncode == 0, res.stderr
    meta = read_checkpoint(tmp_path / "checkpoints" / "last.pt")["meta"]
    assert meta["train_cfg"]["demonstrator"] == "lookahead" and meta["algo_cfg"]["demo_weight"] == 1.0
