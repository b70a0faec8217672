"""Where training time goes: env frames per second, updates per second, and the time split.

Runs a few training iterations of a learner on a scenario with the real runner and reports the
wall time spent collecting, updating (sampling, loss, backward, optimizer, target) and evaluating.
``frames_per_s`` is frames / collection time, collection being everything but updates and
evaluation (so it includes the checkpoint writes, reported apart as ``split_s.save``). Within
collection it splits the time into the simulation (``BatchCore`` steps and resets), the policy
calls, the replay-buffer writes, the checkpoint writes and the rest: the TorchRL and tensordict
machinery (the env wrapper, reward transforms, step_mdp, the Collector).

    python benchmarks/train_throughput.py [--env site10x100] [--algo iql] [--encoder mlp|slots|attention] [--iterations 10]
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path

import torch

import arl.algos.iql
import arl.train
from arl.envs.config import load_scenario
from arl.envs.core import BatchCore
from arl.registry import algorithm_config
from arl.train import Trainer, TrainConfig

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="site10x100")
    parser.add_argument("--algo", default="iql")
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--n-envs", type=int, default=8)
    parser.add_argument("--steps-per-env", type=int, default=160)
    parser.add_argument("--updates-per-batch", type=int, default=16)
    parser.add_argument("--encoder", default="mlp", help="the learner's Q-network encoder (algo.encoder: mlp, slots or attention)")
    parser.add_argument("--output", default="results/train_throughput.json")
    args = parser.parse_args()
    seconds = dict.fromkeys(("update", "evaluate", "sim", "policy", "buffer", "save"), 0.0)

    def clocked(fn, name):
        def timed(*a, **k):
            start = time.perf_counter()
            out = fn(*a, **k)
            seconds[name] += time.perf_counter() - start
            return out

        return timed

    BatchCore.step, BatchCore.reset = clocked(BatchCore.step, "sim"), clocked(BatchCore.reset, "sim")
    make_policy = arl.algos.iql.collection_policy

    def timed_policy(policy):
        policy = make_policy(policy)
        policy.forward = clocked(policy.forward, "policy")
        return policy

    arl.algos.iql.collection_policy = timed_policy
    with tempfile.TemporaryDirectory() as tmp:
        cfg = TrainConfig(n_envs=args.n_envs, steps_per_env=args.steps_per_env, iterations=args.iterations,
                          eval_every=args.iterations, eval_episodes=2, checkpoint_every=10**9, progress=False)
        algo = algorithm_config(args.algo, {"updates_per_batch": args.updates_per_batch, "encoder": args.encoder})
        trainer = Trainer(load_scenario(args.env), args.algo, algo, PAPER, cfg, Path(tmp), loggers=[])
        evaluate = clocked(trainer.evaluate, "evaluate")

        def evaluate_apart(*a, **k):
            sim = seconds["sim"]
            out = evaluate(*a, **k)
            seconds["sim"] = sim  # the harness's simulation is evaluation time
            return out

        trainer.evaluate = evaluate_apart
        trainer._update = clocked(trainer._update, "update")
        trainer.algo.buffer.extend = clocked(trainer.algo.buffer.extend, "buffer")
        trainer.save = clocked(trainer.save, "save")
        start = time.perf_counter()
        state = trainer.train()
        wall = time.perf_counter() - start
    collect = wall - seconds["update"] - seconds["evaluate"]
    torchrl = collect - seconds["sim"] - seconds["policy"] - seconds["buffer"] - seconds["save"]
    row = {
        "env": args.env,
        "algo": args.algo,
        "encoder": args.encoder,
        "n_envs": args.n_envs,
        "frames": state.frames,
        "updates": state.updates,
        "wall_s": round(wall, 2),
        "frames_per_s": round(state.frames / collect, 1),
        "updates_per_s": round(state.updates / max(seconds["update"], 1e-9), 1),
        "share_collect": round(collect / wall, 3),
        "share_update": round(seconds["update"] / wall, 3),
        "share_evaluate": round(seconds["evaluate"] / wall, 3),
        "split_s": {"collect": round(collect, 2), **{k: round(v, 2) for k, v in seconds.items()},
                    "torchrl_and_rest": round(torchrl, 2)},
        "machine": {"cpu": platform.machine(), "torch": torch.__version__, "threads": torch.get_num_threads()},
    }
    print(json.dumps(row, indent=2))
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(json.dumps(row, indent=2))


if __name__ == "__main__":
    main()
