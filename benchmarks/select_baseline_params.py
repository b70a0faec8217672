"""Choose every classical baseline's parameters on the suite's selection seeds, the same way for all.

For each method: first its own parameter over the grid below (the shared battery rule at its
default), then ``recharge_below`` over {0.05, 0.1, 0.2, 0.3} at the best of those, then
``recharge_when_idle`` (top up the battery when nothing is offered, or wait). The score is the
suite's aggregate normalized TCT (mean over scenarios of censored TCT / lower bound) on the
selection seeds (``--seed``, default 5000), which no reported result uses: the suite's tables use
``eval.seed`` 0. Ties keep the earlier (default-side) value. Writes ``selection.json`` (every
configuration's score) and ``selection.md`` to ``--output``; the methods of an earlier run there
that this one does not repeat are kept.

    python benchmarks/select_baseline_params.py [--suite allocation] [--episodes 5] [--seed 5000] \
        [--methods ptq,greedy,...] [--output results/baseline_params]
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from arl.evaluation import evaluate
from arl.registry import algorithm_config, make_policy
from arl.suite import aggregate, load_suite

GRIDS: dict[str, dict[str, list]] = {
    "ptq": {},
    "greedy": {},
    "auction": {},
    "planner": {"replan_interval": [0.0, 2.0, 5.0]},
    "lookahead": {"horizon": [0.0, 10.0, 20.0, 40.0]},
    "cbba": {"bundle_length": [1, 2, 3, 5]},
}
RULE = {"recharge_below": [0.2, 0.1, 0.3, 0.05], "recharge_when_idle": [True, False]}  # the shared battery rule; defaults first


def score(suite, method: str, params: dict, episodes: int, seed: int) -> float:
    """Aggregate normalized TCT of one configuration on the selection seeds."""
    results = {
        s.name: [evaluate(s.site, method, lambda: make_policy(method, params), episodes, seed, progress=False)]
        for s in suite.scenarios
    }
    return aggregate(results)[0]["tct_norm_mean"]


def select(suite, method: str, episodes: int, seed: int, log: list) -> dict:
    """The chosen parameters of ``method`` (coordinate search, see the module docstring)."""
    best: dict = {}
    grid = [(k, v) for k, values in {**GRIDS[method], **RULE}.items() for v in values]
    for key in dict.fromkeys(k for k, _ in grid):
        scores = []
        for value in [v for k, v in grid if k == key]:
            params = {**best, key: value}
            algorithm_config(method, params)  # a bad grid value fails here, with the field named
            start = time.perf_counter()
            s = score(suite, method, params, episodes, seed)
            log.append({"method": method, "params": params, "tct_norm": s, "wall_s": time.perf_counter() - start})
            print(f"{method} {params}: {s:.4f}", flush=True)
            scores.append((s, value))
        best[key] = min(scores, key=lambda sv: sv[0])[1]
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="allocation")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--seed", type=int, default=5000)
    parser.add_argument("--methods", default=",".join(GRIDS))
    parser.add_argument("--output", type=Path, default=Path("results/baseline_params"))
    args = parser.parse_args()
    suite = load_suite(args.suite)
    log: list = []
    start = time.perf_counter()
    chosen = {m: select(suite, m, args.episodes, args.seed, log) for m in args.methods.split(",")}
    args.output.mkdir(parents=True, exist_ok=True)
    path = args.output / "selection.json"
    ran = set(chosen)
    if path.exists():
        earlier = json.loads(path.read_text())
        if (earlier["suite"], earlier["episodes"], earlier["seed"]) == (suite.name, args.episodes, args.seed):
            chosen = {**{m: p for m, p in earlier["chosen"].items() if m not in ran}, **chosen}
            log = [r for r in earlier["runs"] if r["method"] not in ran] + log
    meta = {"suite": suite.name, "episodes": args.episodes, "seed": args.seed,
            "machine": f"{platform.processor() or platform.machine()}, {platform.python_version()}"}
    print(f"wall time of this run: {time.perf_counter() - start:.0f} s")
    path.write_text(json.dumps({**meta, "chosen": chosen, "runs": log}, indent=2))
    lines = [f"Suite `{suite.name}`, {args.episodes} episodes per scenario on selection seed {args.seed}; "
             "score = aggregate normalized TCT (lower is better).", "",
             "| method | parameters | score |", "|---|---|---|"]
    lines += [f"| {r['method']} | {r['params']} | {r['tct_norm']:.4f} |" for r in log]
    lines += ["", "Chosen: " + "; ".join(f"`{m}` {p}" for m, p in chosen.items())]
    (args.output / "selection.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
