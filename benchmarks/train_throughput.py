"""Where training time goes: env frames per second, updates per second, and the time split.

Runs a few training iterations of a learner on a scenario with the real runner and reports the
wall time spent collecting (env stepping + policy calls), updating (sampling, loss, backward,
optimizer, target) and evaluating.

    python benchmarks/train_throughput.py [--env site10x100] [--algo iql] [--iterations 10]
"""

from __future__ import annotations

import argparse
import json
import platform
import tempfile
import time
from pathlib import Path

import torch

from arl.envs.config import load_scenario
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
    parser.add_argument("--output", default="results/train_throughput.json")
    args = parser.parse_args()
    timers = {"update": 0.0, "evaluate": 0.0}
    with tempfile.TemporaryDirectory() as tmp:
        cfg = TrainConfig(n_envs=args.n_envs, steps_per_env=args.steps_per_env, iterations=args.iterations,
                          eval_every=args.iterations, eval_episodes=2, checkpoint_every=10**9, progress=False)
        algo = algorithm_config(args.algo, {"updates_per_batch": args.updates_per_batch})
        trainer = Trainer(load_scenario(args.env), args.algo, algo, PAPER, cfg, Path(tmp), loggers=[])
        for name in timers:
            real = getattr(trainer, f"_{name}" if name == "update" else name)

            def timed(*a, _real=real, _name=name, **k):
                start = time.perf_counter()
                out = _real(*a, **k)
                timers[_name] += time.perf_counter() - start
                return out

            setattr(trainer, f"_{name}" if name == "update" else name, timed)
        start = time.perf_counter()
        state = trainer.train()
        wall = time.perf_counter() - start
    collect = wall - timers["update"] - timers["evaluate"]
    row = {
        "env": args.env,
        "algo": args.algo,
        "n_envs": args.n_envs,
        "frames": state.frames,
        "updates": state.updates,
        "wall_s": round(wall, 2),
        "frames_per_s": round(state.frames / collect, 1),
        "updates_per_s": round(state.updates / max(timers["update"], 1e-9), 1),
        "share_collect": round(collect / wall, 3),
        "share_update": round(timers["update"] / wall, 3),
        "share_evaluate": round(timers["evaluate"] / wall, 3),
        "machine": {"cpu": platform.machine(), "torch": torch.__version__, "threads": torch.get_num_threads()},
    }
    print(json.dumps(row, indent=2))
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(json.dumps(row, indent=2))


if __name__ == "__main__":
    main()
