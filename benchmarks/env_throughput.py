"""Env throughput with random legal actions: choices, robot decisions and site steps per wall second.

For each scenario it runs the PettingZoo env and the TorchRL env at B=1 and B=32 for a fixed wall
budget, timing in the same run the pymunk part of every physics substep (velocity commands in,
pymunk's step, state out, for every stepped site: the floor) and printing the share of wall time
spent there. Each case starts with a few untimed steps, so numba's one-off compilation of the
kernels is not counted, and is repeated; the table shows the median run.

"Choices" (the headline figure) counts the robot decisions that had more than one legal action (a
real allocation decision); "robot decisions" counts every robot action the policy produced (B x N
per env step, busy robots included); "site steps" counts decision epochs of single sites (B per
env step of a batched env).

``--soak N`` then runs N consecutive episodes of the first scenario through the TorchRL env
(``--soak-batch`` sites side by side) and records the process's resident memory (VmRSS) after each
finished episode: the growth from episode 50 to the end must stay below 5%.

    python benchmarks/env_throughput.py [--seconds 10] [--repeats 3] [--scenarios site10x100 site50x1000] [--soak 1000]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path
from typing import Callable

import numpy as np
import torch

import arl
from arl.envs import ConstructionEnv
from arl.envs.bodies import RobotWorlds
from arl.envs.codes import Event
from arl.envs.keys import AGENT_ACTION, AGENT_ACTION_MASK, event_key


def _masked_random(mask: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return np.where(mask, rng.random(mask.shape), -1.0).argmax(-1)


WARMUP_STEPS = 20  # untimed steps first: numba compiles (or loads from its cache) the kernels on first use


def _timed(step: Callable[[], tuple[float, int]], seconds: float, worlds: RobotWorlds) -> tuple[float, int, int, float, float]:
    """Run ``step`` (returns simulated seconds and choices) for ``seconds`` of wall time after the
    warm-up; return simulated s, steps, choices, wall s and the seconds spent in pymunk (what
    ``worlds``, the env's pymunk worlds, clocked: the robots' velocity commands in, pymunk's step,
    positions and velocities back, for all sites stepped in a substep)."""
    for _ in range(WARMUP_STEPS):
        step()
    sim, steps, choices = 0.0, 0, 0
    pymunk_start = worlds.seconds
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        s, c = step()
        sim += s
        choices += c
        steps += 1
    wall = time.perf_counter() - start
    return sim, steps, choices, wall, worlds.seconds - pymunk_start


def bench_pettingzoo(scenario: str, seconds: float) -> dict:
    env = ConstructionEnv(scenario)
    rng = np.random.default_rng(0)
    agents = env.possible_agents
    state = {"obs": env.reset(seed=0)[0], "episode": 0}

    def step() -> tuple[float, int]:
        mask = np.stack([state["obs"][a]["action_mask"] for a in agents]).astype(bool)
        actions = _masked_random(mask, rng)
        t0 = env.site.time
        state["obs"], *_ = env.step({a: int(actions[i]) for i, a in enumerate(agents)})
        sim = env.site.time - t0
        if not env.agents:
            state["episode"] += 1
            state["obs"], _ = env.reset(seed=state["episode"])
        return sim, int((mask.sum(1) > 1).sum())

    return _result("pettingzoo", 1, env.site.n, *_timed(step, seconds, env.site.store.worlds))


def _random_legal_step(env, td, gen: torch.Generator) -> tuple:
    """One TorchRL env step with a uniformly random legal action per robot: (step output, the next
    step's input, the mask the actions were drawn under)."""
    mask = td.get(AGENT_ACTION_MASK)
    td.set(AGENT_ACTION, torch.rand(mask.shape, generator=gen).masked_fill(~mask, -1.0).argmax(-1))
    out, nxt = env.step_and_maybe_reset(td)
    return out, nxt, mask


def bench_torchrl(scenario: str, batch: int, seconds: float) -> dict:
    # the bare env (reward=None), as before rewards moved to transforms; train_throughput.py times them
    env = arl.make_env(scenario, batch_size=(batch,) if batch > 1 else (), reward=None)
    env.set_seed(0)
    gen = torch.Generator().manual_seed(0)
    state = {"td": env.reset()}

    def step() -> tuple[float, int]:
        out, state["td"], mask = _random_legal_step(env, state["td"], gen)
        sim = float(out.get(("next", *event_key(Event.ELAPSED))).reshape(batch, -1)[:, 0].sum())
        return sim, int((mask.sum(-1) > 1).sum())

    return _result(f"torchrl B={batch}", batch, env.n_agents, *_timed(step, seconds, env.core.store.worlds))


def _result(api, batch, n_robots, sim, steps, choices, wall, pymunk_s) -> dict:
    return {
        "api": api,
        "batch": batch,
        "robots": n_robots,
        "wall_s": round(wall, 2),
        "choices_per_s": round(choices / wall, 1),
        "robot_decisions_per_s": round(steps * batch * n_robots / wall, 1),
        "site_steps_per_s": round(steps * batch / wall, 1),
        "env_steps_per_s": round(steps / wall, 1),
        "sim_s_per_wall_s": round(sim / wall, 1),
        "pymunk_share": round(pymunk_s / wall, 3),
    }


def _rss_mib() -> float:
    """Resident memory of this process (VmRSS), MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


SOAK_BASELINE = 50  # episodes before the memory reference point (allocator and caches warmed up)


def soak(scenario: str, episodes: int, batch: int) -> dict:
    """Run ``episodes`` consecutive episodes (random legal actions) and record the resident memory
    after each finished one; growth is measured from episode ``SOAK_BASELINE`` to the last."""
    if episodes <= SOAK_BASELINE:
        raise SystemExit(f"--soak: must be more than {SOAK_BASELINE} episodes, got {episodes}")
    env = arl.make_env(scenario, batch_size=(batch,) if batch > 1 else (), reward=None)
    env.set_seed(0)
    gen = torch.Generator().manual_seed(0)
    td = env.reset()
    done_key = ("next", "done")
    rss, finished, steps = [], 0, 0
    start = time.perf_counter()
    while finished < episodes:
        out, td, _ = _random_legal_step(env, td, gen)
        steps += 1
        for _ in range(int(out.get(done_key).sum())):
            finished += 1
            rss.append(_rss_mib())
    wall = time.perf_counter() - start
    ref, last = rss[SOAK_BASELINE - 1], rss[episodes - 1]
    return {
        "scenario": scenario,
        "episodes": episodes,
        "batch": batch,
        "wall_s": round(wall, 1),
        "episodes_per_s": round(finished / wall, 2),
        "rss_mib_first": round(rss[0], 1),
        f"rss_mib_at_{SOAK_BASELINE}": round(ref, 1),
        "rss_mib_last": round(last, 1),
        "rss_mib_max": round(max(rss), 1),
        "rss_growth_after_first_50": round((last - ref) / ref, 4),
        "rss_growth_below_5_percent": (last - ref) / ref < 0.05,
    }


def _median(runs: list[dict]) -> dict:
    """Per-figure median over repeated runs of one case (the dev machine's speed varies by tens of
    percent from minute to minute, so a single run is not a figure)."""
    return {k: (float(np.median([r[k] for r in runs])) if isinstance(v, float) else v) for k, v in runs[0].items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="wall budget per run")
    parser.add_argument("--scenarios", nargs="+", default=["site10x100", "site50x1000"])
    parser.add_argument("--batches", nargs="+", type=int, default=[1, 32])
    parser.add_argument("--repeats", type=int, default=3, help="runs per case; the table shows their median")
    parser.add_argument("--output", default="results/env_throughput.json")
    parser.add_argument("--soak", type=int, default=0, help="then run this many consecutive episodes and record memory growth")
    parser.add_argument("--soak-batch", type=int, default=8, help="sites side by side in the soak run")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = []
    print("| scenario | API | choices / s | robot decisions / s | site steps / s | env steps / s | simulated s / wall s | pymunk share |")
    for scenario in args.scenarios:
        cases = [lambda: bench_pettingzoo(scenario, args.seconds)]
        cases += [lambda b=b: bench_torchrl(scenario, b, args.seconds) for b in args.batches]
        for case in cases:
            runs = [case() for _ in range(args.repeats)]
            row = {"scenario": scenario, **_median(runs), "runs": runs}
            rows.append(row)
            print(
                f"| {row['scenario']} | {row['api']} | {row['choices_per_s']} | {row['robot_decisions_per_s']} "
                f"| {row['site_steps_per_s']} | {row['env_steps_per_s']} | {row['sim_s_per_wall_s']} "
                f"| {100 * row['pymunk_share']:.0f}% |",
                flush=True,
            )
    machine = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(), "python": platform.python_version(), "torch": torch.__version__}
    report = {"machine": machine, "seconds_per_run": args.seconds, "repeats": args.repeats, "headline": "choices_per_s", "rows": rows}
    if args.soak:
        report["soak"] = soak(args.scenarios[0], args.soak, args.soak_batch)
        print(json.dumps(report["soak"], indent=2), flush=True)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
