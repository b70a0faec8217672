"""Compare trained checkpoints (and classical methods) on validation scenarios of a training
distribution: the model-selection step of the generalists, never the test split.

Draws ``--scenarios`` scenarios from the distribution with ``--seed`` (as ``arl train`` draws its
validation scenarios from ``train.eval_seed``; pick a seed other than the runs' own ``eval_seed``
for a fresh validation set), plays ``--episodes`` episodes of every method on each (the same
episode seeds for all), and prints per method the mean normalized censored TCT and EC over the
scenarios with a bootstrap 95% CI over the scenarios (they are a draw of the distribution: a
cluster bootstrap of their means over episodes), and with ``--methods`` the paired difference to
the best classical one (``arl.suite.aggregate`` with ``drawn``). Each checkpoint plays with its
own observation settings (from its meta). With ``--per-scenario PATH`` it also prints each scenario (structure,
heavy carriers, supply) with every player's figure, and writes every episode's row to ``PATH``:
where a learner loses to the classical methods, on which kinds of scenario. With ``--variants
4,5`` it draws from only those variants of the distribution (a validation set of one kind of
scenario, such as heterogeneous fleets). ``--fresh [NAME]`` plays one of the generalists' decision
sets (:data:`DECISION_SETS`: ``fresh40``, the default, 40 scenarios in three sets; ``fresh96``, 96
scenarios) set by set instead of one set, each set's episodes into ``PATH``'s name with ``_SEED``
added. ``--select OUT`` copies the checkpoint with the lowest mean normalized censored TCT on the
set to ``OUT``: model selection among a run's kept policies (``train.keep_evaluated``) on a set
other than the decision sets, which stay for the decisions.

    python benchmarks/validate_checkpoints.py --distribution generalist_teams \\
        --checkpoints runs/a/checkpoints/best.pt runs/b/checkpoints/best.pt --methods greedy,lookahead
    python benchmarks/validate_checkpoints.py --distribution generalist --checkpoints best.pt --fresh \\
        --per-scenario results/generalist/selection/marginal/fresh_LABEL.csv
    python benchmarks/validate_checkpoints.py --distribution generalist --checkpoints best.pt --fresh fresh96 \\
        --methods lookahead --per-scenario results/generalist/selection/marginal/fresh_LABEL.csv
    python benchmarks/validate_checkpoints.py --distribution generalist --checkpoints RUN/checkpoints/eval_*.pt \\
        --scenarios 48 --episodes 1 --seed 50000 --select RUN/checkpoints/selected.pt
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path
from typing import NamedTuple, Sequence

import numpy as np

from arl.envs.config import ConfigError, SiteConfig, load_scenario
from arl.envs.scenarios import load_scenario_distribution
from arl.evaluation import Evaluation, evaluate, write_csv
from arl.registry import make_policy
from arl.suite import aggregate, interval, load_suite
from arl.train import read_checkpoint


def checkpoint_site(path: Path) -> tuple[str, SiteConfig]:
    """The algorithm and training scenario (observation settings included) of a checkpoint."""
    meta = read_checkpoint(path)["meta"]
    return meta["algo"], load_scenario(meta["site"])


class ValidationSet(NamedTuple):
    """Validation scenarios of a distribution: the seed that draws them and their episode seeds,
    how many scenarios, how many episodes on each."""

    seed: int
    scenarios: int
    episodes: int


# the generalists' decision sets (results/generalist/selection/): seeds that no run validates on
# during training (train.eval_seed), that no selection uses and that never draw the test split.
# fresh40 decided the screens up to class_nets, fresh96 class_nets_more; since then the validation suite
# (configs/suite/validation.yaml, results/generalist/selection/validation_suite.md) decides instead
DECISION_SETS = {
    "fresh40": (ValidationSet(20_000, 8, 5), ValidationSet(30_000, 16, 5), ValidationSet(40_000, 16, 4)),
    "fresh96": (ValidationSet(60_000, 96, 2),),
}
DEFAULT_SET = ValidationSet(20_000, 8, 5)  # what --seed, --scenarios and --episodes default to


class Validation(NamedTuple):
    """What :func:`validate` measured."""

    sites: list[SiteConfig]  # the drawn scenarios (with the first checkpoint's observation settings)
    rows: list[dict]  # the aggregate row of every checkpoint and method (:func:`arl.suite.aggregate`)
    episodes: list[dict]  # one row per episode: its metrics (method: the player), what the scenario is, censored normalized TCT


def _scenario_fields(index: int, site: SiteConfig) -> dict:
    """What a per-episode row says about the scenario it was played on."""
    return {"scenario": f"scenario{index}", "structure": site.structure, "n_depots": site.site.n_depots,
            "depot_supply": site.site.depot_supply, "n_types": site.blocks.n_types, "n_heavy": site.fleet.n_heavy,
            "deliveries_initial": site.deliveries.initial}


def draw_scenarios(distribution: str, seed: int, scenarios: int, like: SiteConfig | None,
                   variants: Sequence[int] | None = None) -> list[SiteConfig]:
    """The ``scenarios`` validation scenarios of ``distribution`` that ``seed`` draws (as ``arl
    train`` draws its own from ``train.eval_seed``), with the observation settings of ``like``;
    with ``variants``, of only those variants of the distribution (indices into its list)."""
    dist = load_scenario_distribution(distribution)
    if variants is not None:
        dist = dist.restricted(variants)
    return [dist.sample(np.random.default_rng([seed, i]), like=like) for i in range(scenarios)]


def validate(distribution: str, checkpoints: list[Path], methods: list[str], scenarios: int, episodes: int,
             seed: int, params_suite: str = "allocation", variants: Sequence[int] | None = None) -> Validation:
    """Every checkpoint and method on ``scenarios`` scenarios drawn from ``distribution`` (only
    its ``variants``, if given) with ``seed``, ``episodes`` episodes each; a checkpoint's rows are
    labelled ``#i algo``; methods play with the parameters chosen on ``params_suite``."""
    params = load_suite(params_suite).params
    draw = lambda like: draw_scenarios(distribution, seed, scenarios, like, variants)  # noqa: E731
    players = []
    for i, path in enumerate(checkpoints):
        algo, like = checkpoint_site(path)
        players.append((f"#{i} {algo}", algo, path, draw(like)))
    first = players[0][3] if players else draw(None)
    players += [(m, m, None, first) for m in methods]
    results: dict[str, list[Evaluation]] = {}
    for j in range(scenarios):
        results[f"scenario{j}"] = [
            evaluate(sites[j], label, lambda: make_policy(algo, params.get(algo), checkpoint=path, site=sites[j]), episodes, seed,
                     progress=False)
            for label, algo, path, sites in players]
    per_episode = [{**row, **_scenario_fields(j, first[j]), "tct_censored_normalized": norm}
                   for j in range(scenarios) for ev in results[f"scenario{j}"]
                   for norm, row in zip(ev.censored_normalized(), ev.rows)]
    return Validation(first, aggregate(results, drawn=True), per_episode)


def per_scenario_table(episodes: list[dict]) -> str:
    """Markdown: each scenario (structure, heavy carriers, supply) with every player's mean
    censored normalized TCT and its successes over its episodes."""
    players = list(dict.fromkeys(r["method"] for r in episodes))
    lines = ["| scenario | structure | heavy | supply | " + " | ".join(players) + " |", "|---" * (4 + len(players)) + "|"]
    for scenario in dict.fromkeys(r["scenario"] for r in episodes):
        rows = [r for r in episodes if r["scenario"] == scenario]
        cells = []
        for p in players:
            mine = [r for r in rows if r["method"] == p]
            cells.append(f"{np.mean([r['tct_censored_normalized'] for r in mine]):.3f} "
                         f"({sum(bool(r['success']) for r in mine)}/{len(mine)})")
        first = rows[0]
        lines.append(f"| {scenario} | {first['structure']} | {first['n_heavy']} | {first['depot_supply']} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def variant_indices(text: str) -> list[int]:
    """``--variants``: comma-separated integers."""
    try:
        return [int(i) for i in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"comma-separated variant indices, got {text!r}") from None


def set_csv(path: Path, seed: int) -> Path:
    """Where ``--fresh`` writes the episodes of the set drawn with ``seed``: ``path`` with ``_SEED`` added."""
    return path.with_name(f"{path.stem}_{seed}{path.suffix}")


def report(args: argparse.Namespace, vset: ValidationSet, per_scenario: Path | None) -> list[dict]:
    """Plays one validation set and prints its table (and with ``per_scenario`` its scenarios,
    writing the episodes there); returns its aggregate rows."""
    methods = [m for m in args.methods.split(",") if m]
    sites, rows, episodes = validate(args.distribution, args.checkpoints, methods, vset.scenarios, vset.episodes,
                                     vset.seed, args.params_suite, args.variants)
    only = "" if args.variants is None else f" (variants {','.join(map(str, args.variants))})"
    print(f"{vset.scenarios} scenarios of {args.distribution}{only} drawn with seed {vset.seed} (team sizes "
          f"{[s.n_robots for s in sites]}), {vset.episodes} episodes each; checkpoints: "
          + ", ".join(f"#{i} {p}" for i, p in enumerate(args.checkpoints)) + "\n")
    print("| method | norm. censored TCT [95% CI] | − best classical [paired 95% CI] | EC (kJ) [95% CI] | SR (%) |")
    print("|---|---|---|---|---|")
    for r in rows:
        vs = (f"{r['vs_best_mean']:+.3f} {interval(r['vs_best_ci_lo'], r['vs_best_ci_hi'], '+.3f')} ({r['vs_best_classical']})"
              if "vs_best_mean" in r else "")
        print(f"| {r['method']} | {r['tct_norm_mean']:.3f} {interval(r['tct_norm_ci_lo'], r['tct_norm_ci_hi'])} | {vs} "
              f"| {r['ec_mean']:.1f} {interval(r['ec_ci_lo'], r['ec_ci_hi'], '.1f')} | {r['sr']:.1f} |")
    if per_scenario is not None:
        write_csv(per_scenario, episodes)
        print("\nPer scenario: mean normalized censored TCT (episodes finished of played)\n")
        print(per_scenario_table(episodes))
    return rows


def select(checkpoints: list[Path], rows: list[dict], out: Path) -> Path:
    """Copies the checkpoint whose aggregate row (labelled ``#i ALGO`` by :func:`validate`) has
    the lowest mean normalized censored TCT to ``out``, a new file (``FileExistsError`` if there is
    one: nothing saved is overwritten); returns the chosen checkpoint."""
    scores = {r["method"].split()[0]: r["tct_norm_mean"] for r in rows if r["method"].startswith("#")}
    best = min(range(len(checkpoints)), key=lambda i: scores[f"#{i}"])
    with open(checkpoints[best], "rb") as src, open(out, "xb") as dst:
        shutil.copyfileobj(src, dst)
    return checkpoints[best]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--distribution", required=True)
    parser.add_argument("--checkpoints", nargs="+", type=Path, required=True)
    parser.add_argument("--methods", default="", help="comma-separated classical methods to compare with")
    parser.add_argument("--scenarios", type=int, default=None, help=f"how many scenarios (default {DEFAULT_SET.scenarios})")
    parser.add_argument("--episodes", type=int, default=None, help=f"episodes on each (default {DEFAULT_SET.episodes})")
    parser.add_argument("--seed", type=int, default=None,
                        help=f"draws the scenarios and the episode seeds (default {DEFAULT_SET.seed})")
    parser.add_argument("--fresh", nargs="?", const="fresh40", default=None, choices=sorted(DECISION_SETS),
                        help="play this decision set of DECISION_SETS (default fresh40) instead of "
                             "--scenarios/--episodes/--seed")
    parser.add_argument("--params-suite", default="allocation", help="the suite whose chosen parameters the methods play with")
    parser.add_argument("--variants", type=variant_indices, default=None,
                        help="comma-separated indices of the distribution's variants to draw from (default: all)")
    parser.add_argument("--per-scenario", type=Path, default=None,
                        help="also print each scenario's figures and write every episode's row to this CSV "
                             "(with --fresh: one CSV per set, _SEED added to the name)")
    parser.add_argument("--select", type=Path, default=None,
                        help="copy the checkpoint with the lowest mean normalized censored TCT to this new file")
    args = parser.parse_args()
    if args.per_scenario is not None and not args.per_scenario.parent.is_dir():
        parser.error(f"--per-scenario: folder {args.per_scenario.parent} does not exist")
    given = {k: v for k, v in (("seed", args.seed), ("scenarios", args.scenarios), ("episodes", args.episodes)) if v is not None}
    if args.fresh and given:
        parser.error(f"--fresh: plays the decision set {args.fresh}; leave out --scenarios, --episodes and --seed")
    if args.select is not None and args.fresh:
        parser.error("--select: chooses on one set; the decision sets are kept for the decisions, leave out --fresh")
    if args.select is not None and args.select.exists():
        parser.error(f"--select: {args.select} exists; give a new file")
    if args.select is not None and not args.select.parent.is_dir():
        parser.error(f"--select: folder {args.select.parent} does not exist")
    sets = DECISION_SETS[args.fresh] if args.fresh else (DEFAULT_SET._replace(**given),)
    try:
        for vset in sets:
            if args.fresh:
                print(f"== seed {vset.seed} {vset.scenarios} x {vset.episodes}")
            per_scenario = set_csv(args.per_scenario, vset.seed) if args.fresh and args.per_scenario else args.per_scenario
            rows = report(args, vset, per_scenario)
        if args.select is not None:  # one set (--fresh is refused with --select)
            chosen = select(args.checkpoints, rows, args.select)
            print(f"\nselected {chosen} -> {args.select}")
    except ConfigError as e:
        parser.error(str(e))
    except FileExistsError:
        parser.error(f"--select: {args.select} appeared while the set was played; kept as it is, nothing copied")


if __name__ == "__main__":
    main()
