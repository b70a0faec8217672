"""Trace one validation episode of a checkpoint or a classical method: which tasks each heavy
carrier took, in order, and how the episode ended; where a learner loses to the classical methods
on heterogeneous fleets, what it does.

    python benchmarks/trace_episode.py --distribution generalist --seed 10000 --episodes 4 \\
        --scenario 2 --episode 3 --player runs/a/checkpoints/best.pt   # or --player lookahead

plays episode ``--episode`` of the ``--episodes`` that ``validate_checkpoints.py`` plays on
scenario ``--scenario`` of the validation scenarios ``--seed`` draws (``--seed 10000`` and
``--episodes 4``: the training-time validation of ``arl train``'s defaults).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import NamedTuple, Sequence

import numpy as np

from arl.algos.base import DecisionContext
from arl.envs.codes import STATUS_NAMES
from arl.envs.config import ConfigError
from arl.envs.core import EnvCore
from arl.evaluation import episode_seeds, run_episode
from arl.registry import make_policy
from arl.suite import load_suite
from validate_checkpoints import checkpoint_site, draw_scenarios, variant_indices


class Trace(NamedTuple):
    """What :func:`trace` saw."""

    metrics: dict  # the episode's metrics row (arl.evaluation.run_episode)
    heavy: list[int]  # the robots that can lift more than the lightest robot
    taken: dict[int, list[tuple[float, int, bool]]]  # heavy robot -> (time first held, block, heavy block?) in order
    end_status: list[str]  # every robot's status at the end
    end_task: list[int]  # the block each robot held at the end (-1 none)


def trace(distribution: str, seed: int, episodes: int, scenario: int, episode: int, player: str,
          params_suite: str = "allocation", variants: Sequence[int] | None = None) -> Trace:
    """Play the episode (``player``: a checkpoint path or a classical method's name) of the
    validation scenarios that ``validate_checkpoints`` draws with the same arguments, and record
    the tasks each heavy carrier took."""
    path = Path(player) if player.endswith(".pt") else None
    algo, like = checkpoint_site(path) if path else (player, None)
    site = draw_scenarios(distribution, seed, scenario + 1, like, variants)[scenario]
    core = EnvCore(site)
    policy = make_policy(algo, load_suite(params_suite).params.get(algo), checkpoint=path, site=site)
    payload, mass = core.site.state.payload_limit, core.site.state.block_mass
    heavy = np.flatnonzero(payload > payload.min())
    taken: dict[int, list[tuple[float, int, bool]]] = {int(r): [] for r in heavy}

    def record(ctx: DecisionContext, actions: np.ndarray) -> None:
        for r in heavy:
            block = int(ctx.task[r])
            if block >= 0 and (not taken[r] or taken[r][-1][1] != block):
                taken[r].append((ctx.time, block, bool(mass[block] > payload.min())))

    metrics = run_episode(core, policy, episode_seeds(seed, episodes)[episode], on_decision=record)
    st = core.site.state
    return Trace(metrics, heavy.tolist(), taken, [STATUS_NAMES[s] for s in st.status], st.task.tolist())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--distribution", required=True)
    parser.add_argument("--seed", type=int, default=10_000, help="draws the scenarios and the episode seeds")
    parser.add_argument("--episodes", type=int, default=4, help="episodes per scenario the seeds are drawn for")
    parser.add_argument("--scenario", type=int, required=True)
    parser.add_argument("--episode", type=int, required=True)
    parser.add_argument("--player", required=True, help="a checkpoint (.pt) or a classical method's name")
    parser.add_argument("--params-suite", default="allocation", help="the suite whose chosen parameters a method plays with")
    parser.add_argument("--variants", type=variant_indices, default=None,
                        help="comma-separated indices of the distribution's variants to draw from (default: all)")
    args = parser.parse_args()
    if not 0 <= args.episode < args.episodes:
        parser.error(f"--episode: {args.episode} not in 0..{args.episodes - 1}")
    try:
        t = trace(args.distribution, args.seed, args.episodes, args.scenario, args.episode, args.player, args.params_suite,
                  args.variants)
    except ConfigError as e:
        parser.error(str(e))
    m = t.metrics
    print(f"{args.player} on scenario {args.scenario}, episode {args.episode}: finished {bool(m['success'])}, "
          f"{m['blocks_placed']} of {m['blocks_total']} blocks placed, ended at {m['time']:.1f} s")
    print("end:", ", ".join(f"robot {r} {s}" + (f" holding {b}" if b >= 0 else "")
                            for r, (s, b) in enumerate(zip(t.end_status, t.end_task))))
    n_heavy_blocks = sum(h for r in t.heavy for _, _, h in t.taken[r])
    print(f"heavy carriers {t.heavy}: {n_heavy_blocks} heavy and "
          f"{sum(len(t.taken[r]) for r in t.heavy) - n_heavy_blocks} light blocks taken "
          "(H heavy, l light, @ the first decision epoch at which the carrier held it, s)")
    for r in t.heavy:
        print(f"  robot {r}:", " ".join(f"{'H' if h else 'l'}@{time:.0f}" for time, _, h in t.taken[r]))


if __name__ == "__main__":
    main()
