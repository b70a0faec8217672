"""The learning test: IQL on site_small must clearly beat the random policy (about a minute)."""

import torch

from arl.algos.iql import IQLConfig
from arl.envs.config import load_scenario
from arl.evaluation import evaluate
from arl.registry import make_policy
from arl.train import Trainer, TrainConfig

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}


def test_iql_learns_to_beat_random(tmp_path):
    torch.set_num_threads(1)
    site = load_scenario("site_small")
    train = TrainConfig(n_envs=8, steps_per_env=32, iterations=60, eval_every=60, eval_episodes=10, eval_seed=777,
                        checkpoint_every=60, seed=0, progress=False)
    t = Trainer(site, "iql", IQLConfig(eps_frames=5000), PAPER, train, tmp_path, loggers=[])
    t.train()
    learned = t.evaluate(10)
    rand = evaluate(site, "random", lambda: make_policy("random"), 10, seed=777, progress=False).summary()
    assert learned["sr"] == 100.0
    assert learned["tct_censored_mean"] < rand["tct_censored_mean"] - 3.0, (learned["tct_censored_mean"], rand["tct_censored_mean"])
    assert learned["ec_mean"] < rand["ec_mean"]
