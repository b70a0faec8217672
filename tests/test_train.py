import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from arl.algos.iql import IQLConfig
from arl.envs.config import ConfigError, load_scenario
from arl.registry import ALGORITHMS, algorithm_config, make_policy
from arl.train import Trainer, TrainConfig, TrainingError

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}


def trainer(run_dir, iterations=4, share=False, **algo):
    cfg = IQLConfig(share_params=share, eps_frames=500, batch_size=32, updates_per_batch=2, num_cells=32, **algo)
    train = TrainConfig(n_envs=2, steps_per_env=8, iterations=iterations, eval_every=2, eval_episodes=1,
                        checkpoint_every=2, progress=False)
    return Trainer(load_scenario("site_small"), "iql_shared" if share else "iql", cfg, PAPER, train, run_dir, loggers=[])


LEARNERS = sorted(name for name, spec in ALGORITHMS.items() if spec.learns)


@pytest.mark.parametrize("name", LEARNERS)
def test_smoke_training_of_every_learner_from_config(tmp_path, name):
    params = {"eps_frames": 500, "batch_size": 32, "updates_per_batch": 2, "num_cells": 32}
    train = TrainConfig(n_envs=2, steps_per_env=8, iterations=4, eval_every=2, eval_episodes=1, checkpoint_every=2, progress=False)
    t = Trainer(load_scenario("site_small"), name, algorithm_config(name, params), PAPER, train, tmp_path, loggers=[])
    state = t.train()
    assert state.iteration == 4 and state.frames == 4 * 16 and state.updates == 8
    assert (tmp_path / "checkpoints" / "last.pt").is_file() and (tmp_path / "checkpoints" / "best.pt").is_file()
    assert ALGORITHMS[name].needs_state == t.algo.needs_state
    policy = make_policy(name, params, tmp_path / "checkpoints" / "best.pt", load_scenario("site_small"))
    assert policy.learns


def test_checkpoint_round_trip(tmp_path):
    a = trainer(tmp_path)
    a.train()
    rng_at_save = torch.get_rng_state()
    b = trainer(tmp_path / "other")
    b.load(tmp_path / "checkpoints" / "last.pt")
    for (k, va), vb in zip(a.algo.loss.state_dict().items(), b.algo.loss.state_dict().values()):
        assert torch.equal(va, vb), k
    sa, sb = a.algo.optimizer.state_dict()["state"], b.algo.optimizer.state_dict()["state"]
    assert sa.keys() == sb.keys() and all(torch.equal(sa[i]["exp_avg_sq"], sb[i]["exp_avg_sq"]) for i in sa)
    assert len(a.algo.buffer) == len(b.algo.buffer) == 64
    assert torch.equal(a.algo.buffer[:][("next", "agents", "reward")], b.algo.buffer[:][("next", "agents", "reward")])
    assert torch.equal(b._resume["rng"]["torch"], rng_at_save)
    assert np.array_equal(b._resume["episodes"], a.env.base_env._episodes)
    assert b.state == a.state and float(b.algo.exploration.eps) == float(a.algo.exploration.eps)


def test_interrupted_then_resumed_equals_uninterrupted(tmp_path):
    full = trainer(tmp_path / "full", iterations=6)
    full.train()
    first = trainer(tmp_path / "split", iterations=3)
    first.train()
    resumed = trainer(tmp_path / "split", iterations=6)
    resumed.load(tmp_path / "split" / "checkpoints" / "last.pt")
    resumed.train()
    for k, v in full.algo.loss.state_dict().items():
        assert torch.equal(v, resumed.algo.loss.state_dict()[k]), k
    assert full.state.frames == resumed.state.frames and full.state.updates == resumed.state.updates


def test_ctrl_c_saves_a_checkpoint(tmp_path, monkeypatch):
    t = trainer(tmp_path, iterations=10)
    calls = {"n": 0}
    real = t._update

    def update():
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real()

    monkeypatch.setattr(t, "_update", update)
    with pytest.raises(KeyboardInterrupt):
        t.train()
    resumed = trainer(tmp_path, iterations=10)
    resumed.load(tmp_path / "checkpoints" / "last.pt")
    assert resumed.state.iteration == 2


def test_non_finite_loss_is_reported(tmp_path):
    t = trainer(tmp_path)
    with torch.no_grad():
        next(t.algo.qnet.parameters()).fill_(float("nan"))
    with pytest.raises(TrainingError, match=r"non-finite loss .* at update 0 \(key 'loss'\)"):
        t.train()


def test_missing_and_mismatched_checkpoints(tmp_path):
    t = trainer(tmp_path)
    with pytest.raises(ConfigError, match="checkpoint: .*nope.pt not found"):
        t.load(tmp_path / "nope.pt")
    (tmp_path / "junk.pt").write_text("not a checkpoint")
    with pytest.raises(ConfigError, match="not a readable checkpoint"):
        t.load(tmp_path / "junk.pt")
    t.train()
    other = Trainer(load_scenario("site_small"), "iql", IQLConfig(num_cells=64), PAPER,
                    TrainConfig(n_envs=2, steps_per_env=8, iterations=1, progress=False), tmp_path / "o", loggers=[])
    with pytest.raises(TrainingError, match="its algo_cfg differs"):
        other.load(tmp_path / "checkpoints" / "last.pt")


def arl(*args):
    return subprocess.run([sys.executable, "-m", "arl", *args], capture_output=True, text=True, timeout=600)


def test_cli_train_resume_and_evaluate_from_checkpoint(tmp_path):
    run = tmp_path / "run"
    common = ["algo=iql", "env=site_small", "train.n_envs=2", "train.steps_per_env=8", "train.eval_every=2",
              "train.eval_episodes=1", "train.progress=false", "logger.wandb.mode=disabled", "algo.batch_size=16"]
    res = arl("train", *common, "train.iterations=2", f"output={run}")
    assert res.returncode == 0, res.stderr
    assert (run / "logs" / "scalars" / "train" / "loss.csv").is_file() and (run / "config.yaml").is_file()
    assert (run / "logs" / "scalars" / "reward" / "collaboration.csv").is_file()
    assert (run / "curves.png").stat().st_size > 0
    res = arl("train", *common, "train.iterations=4", f"resume={run}")
    assert res.returncode == 0, res.stderr
    assert "4 iterations" in res.stdout
    out = tmp_path / "eval"
    res = arl("evaluate", "algo=iql", "env=site_small", f"checkpoint={run / 'checkpoints' / 'last.pt'}", "eval.episodes=2", f"output={out}")
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "metrics.json").read_text())["methods"][0]["method"] == "iql"
    res = arl("train", *common, f"output={run}")
    assert res.returncode == 2 and "resume=" in res.stderr


def test_state_ablation_trains_with_the_smaller_observation(tmp_path):
    site = load_scenario("site_small", obs={"use_global": False, "broadcast_period": 20.0})
    train = TrainConfig(n_envs=2, steps_per_env=8, iterations=2, eval_every=2, eval_episodes=1, progress=False)
    t = Trainer(site, "iql", algorithm_config("iql", {"batch_size": 16}), PAPER, train, tmp_path, loggers=[])
    full = Trainer(load_scenario("site_small"), "iql", algorithm_config("iql", {"batch_size": 16}), PAPER, train, tmp_path / "f", loggers=[])
    assert t.meta()["n_obs"] == full.meta()["n_obs"] - full.env.base_env.core.obs.global_size
    assert t.train().iteration == 2
