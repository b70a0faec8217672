"""Where the robots' time goes: the share of robot time in each status, and recharge choices.

Plays ``--episodes`` harness episodes (the seeds of ``eval.seed`` 0) of each method on each chosen
scenario of a suite, with the suite's parameters (and a learned method's checkpoint and its
observation settings), and prints per method the mean TCT, the recharges chosen per episode, the
mean battery charge (share of capacity) at which they were chosen, and the share of robot time
spent in every status (``codes.STATUS_NAMES``). It explains a TCT gap, e.g. a learned agent that
recharges more often, and earlier, than the planners.

    python benchmarks/status_occupancy.py --suite allocation --scenarios heightmap,u_shape \
        --methods iql,lookahead --checkpoint results/generalist/iql/checkpoints/best.pt [--episodes 4]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from arl.algos.base import Policy, decision_context
from arl.envs.codes import STATUS_NAMES
from arl.envs.config import SiteConfig
from arl.envs.core import EnvCore
from arl.evaluation import episode_seeds, policy_seed
from arl.registry import make_policy
from arl.suite import load_suite
from arl.train import read_checkpoint


def occupancy(site: SiteConfig, policy: Policy, episodes: int) -> dict:
    """Mean TCT, recharge choices per episode, the mean battery share at those choices (NaN
    without any) and status shares of ``policy`` on ``site``."""
    share = np.zeros(len(STATUS_NAMES))
    levels, tct = [], []
    for seed in episode_seeds(0, episodes):
        core = EnvCore(site)
        tr = core.reset(seed)
        policy.reset(policy_seed(seed))
        while not (tr.terminated or tr.truncated):
            ctx = decision_context(core.site, tr, policy.needs_errands)
            actions = policy.act(ctx)
            state = core.site.state
            chose = ctx.needs_decision & (actions == ctx.actions.recharge)
            levels.extend(state.battery[chose] / state.battery_capacity[chose])
            status, start = state.status.copy(), core.site.time
            tr = core.step(actions)
            np.add.at(share, status, core.site.time - start)
        tct.append(core.site.time)
    share /= share.sum()
    return {"tct": float(np.mean(tct)), "recharges_per_episode": len(levels) / episodes,
            "battery_at_recharge": float(np.mean(levels)) if levels else float("nan"),
            "status_share": {STATUS_NAMES[i]: round(float(v), 4) for i, v in enumerate(share) if v > 0}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="allocation")
    parser.add_argument("--scenarios", required=True, help="comma-separated scenario names of the suite")
    parser.add_argument("--methods", required=True, help="comma-separated method names")
    parser.add_argument("--checkpoint", default=None, help="for a learned method")
    parser.add_argument("--episodes", type=int, default=4)
    args = parser.parse_args()
    obs = read_checkpoint(args.checkpoint)["meta"]["site"]["obs"] if args.checkpoint else None
    suite = load_suite(args.suite, obs=obs)
    sites = {s.name: s.site for s in suite.scenarios}
    out = {}
    for name in args.scenarios.split(","):
        for method in args.methods.split(","):
            policy = make_policy(method, suite.params.get(method, {}), args.checkpoint, sites[name])
            out[f"{name}/{method}"] = row = occupancy(sites[name], policy, args.episodes)
            print(f"{name} {method}: TCT {row['tct']:.1f} s, {row['recharges_per_episode']:.2f} recharges per episode "
                  f"at {100 * row['battery_at_recharge']:.0f}% battery on average, "
                  f"{row['status_share']}", flush=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
