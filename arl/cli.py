"""The ``arl`` command line.

``arl run`` evaluates the random legal policy on a scenario and writes an episode GIF (the
baselines and the Hydra-based ``evaluate`` / ``benchmark`` commands replace it in later work);
``arl render`` writes a GIF of one episode.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from .algos.random_policy import RandomPolicy
from .envs.config import ConfigError, load_scenario
from .envs.render import write_episode_gif
from .envs.site import Site
from .envs.structure import StructureError


def _run_episodes(site: Site, episodes: int, seed: int) -> list[dict[str, float]]:
    policy = RandomPolicy(seed)
    out = []
    for ep in range(episodes):
        site.reset(seed + ep)
        while not (site.terminated or site.truncated):
            site.step(policy(site.action_mask()))
        out.append(site.episode_metrics())
    return out


def _summary(rows: list[dict[str, float]]) -> dict[str, float]:
    tct = np.array([r["tct"] for r in rows if r["success"]])
    ec = np.array([r["energy"] for r in rows])
    return {
        "episodes": len(rows),
        "tct_mean": float(tct.mean()) if tct.size else float("nan"),
        "tct_std": float(tct.std(ddof=1)) if tct.size > 1 else 0.0,
        "ec_mean": float(ec.mean()),
        "ec_std": float(ec.std(ddof=1)) if ec.size > 1 else 0.0,
        "sr": 100.0 * float(np.mean([r["success"] for r in rows])),
    }


def cmd_run(args: argparse.Namespace) -> int:
    cfg = load_scenario(args.env)
    site = Site(cfg)
    out = Path(args.output)
    if out.exists() and any(out.iterdir()) and not args.overwrite:
        print(f"output: {out} exists and is not empty (pass --overwrite to replace its files)", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    rows = _run_episodes(site, args.episodes, args.seed)
    summary = {"method": "random", "env": cfg.name, **_summary(rows)}
    (out / "metrics.json").write_text(json.dumps({"summary": summary, "episodes": rows}, indent=2))
    frames = write_episode_gif(site, RandomPolicy(args.seed), out / "episode.gif", seed=args.seed)
    print(f"| method | TCT (s, successful) | EC (J) | SR (%) |\n|---|---|---|---|")
    print(
        f"| random | {summary['tct_mean']:.1f} ± {summary['tct_std']:.1f} | "
        f"{summary['ec_mean']:.0f} ± {summary['ec_std']:.0f} | {summary['sr']:.1f} |"
    )
    print(f"{cfg.name}: {args.episodes} episodes; wrote {out / 'metrics.json'} and {out / 'episode.gif'} ({frames} frames)")
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    site = Site(load_scenario(args.env))
    frames = write_episode_gif(site, RandomPolicy(args.seed), args.output, seed=args.seed)
    print(f"wrote {args.output} ({frames} frames)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="arl", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="evaluate the random legal policy and write an episode GIF")
    run.add_argument("--env", default="site10x100", help="scenario name or YAML path")
    run.add_argument("--episodes", type=int, default=5)
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--output", default="outputs/run")
    run.add_argument("--overwrite", action="store_true")
    run.set_defaults(fn=cmd_run)
    render = sub.add_parser("render", help="write a GIF of one episode of the random policy")
    render.add_argument("--env", default="site10x100")
    render.add_argument("--seed", type=int, default=0)
    render.add_argument("--output", default="episode.gif")
    render.set_defaults(fn=cmd_render)
    args = parser.parse_args(argv)
    try:
        return args.fn(args)
    except (ConfigError, StructureError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
