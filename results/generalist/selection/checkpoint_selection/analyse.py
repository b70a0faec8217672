"""The tables of ../checkpoint_selection.md from the files in this folder: per run and kept policy,
its training-time score (32 scenarios x 1 episode, eval_seed 10000), its score on the selection set
(48 x 1, seed 50000: select_sS.csv) and on the fresh 40 (DECISION_SETS['fresh40']: seeds 0 and 1's pick in
../marginal/fresh_select_sS_*.csv, the others in fresh_rest_sS_*.csv, seed 2's in fresh_s2a/b_*.csv); then how well each
selection ranks the policies on the fresh 40 (Spearman's rho per run) and what the best possible
pick would have scored.

    python results/generalist/selection/checkpoint_selection/analyse.py 0 1 2
"""
import csv
import sys
from pathlib import Path

from scipy import stats

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[3] / "benchmarks"))
sys.path.insert(0, str(HERE.parent / "marginal"))
from summary import per_scenario, weighted  # noqa: E402
from validate_checkpoints import DECISION_SETS  # noqa: E402

PICK = 384_000  # the policy both selections chose for seeds 0 and 1: its fresh score is ../marginal/fresh_select_sS_*


def episodes(path: Path) -> list[dict]:
    return list(csv.DictReader(open(path)))


def mean_over_scenarios(rows: list[dict]) -> float:
    """Mean over scenarios of each scenario's mean normalized censored TCT (as ../marginal/summary.py scores a run)."""
    return weighted(per_scenario(rows))


def checkpoint_frames(md: Path) -> list[int]:
    """The frames of the checkpoints #0, #1, ... that a validate_checkpoints report names."""
    named = next(line for line in md.read_text().splitlines() if "checkpoints: #0 " in line)
    return [int(part.split("eval_")[1][:9]) for part in named.split("checkpoints: ")[1].split(", #")]


def by_player(rows: list[dict], frames: list[int]) -> dict[int, list[dict]]:
    out: dict[int, list[dict]] = {f: [] for f in frames}
    for r in rows:
        out[frames[int(r["method"].split()[0][1:])]].append(r)
    return out


def fresh(seed: int) -> dict[int, float]:
    """Each kept policy's mean over the 40 fresh scenarios (scenario names made unique per set),
    from every fresh report of the seed here (fresh_rest_sS, fresh_sSa, ...) and the pick's in ../marginal/."""
    reports = [(md, checkpoint_frames(md)) for md in sorted(HERE.glob(f"fresh_*s{seed}*.md"))]
    pick = HERE.parent / "marginal" / f"fresh_select_s{seed}.md"
    if pick.exists():
        reports.append((pick, [PICK]))
    rows: dict[int, list[dict]] = {}
    for md, frames in reports:
        for vset in DECISION_SETS["fresh40"]:
            for f, rs in by_player(episodes(md.with_name(f"{md.stem}_{vset.seed}.csv")), frames).items():
                rows.setdefault(f, []).extend({**r, "scenario": f"{vset.seed}/{r['scenario']}"} for r in rs)
    return {f: mean_over_scenarios(rs) for f, rs in sorted(rows.items())}


def main(seeds: list[int]) -> None:
    print("| seed | frames | training-time 32 x 1 | selection 48 x 1 | fresh 40 |")
    print("|---|---|---|---|---|")
    summary = []
    for seed in seeds:
        train = {int(f): float(v) for f, v in csv.reader(open(HERE / f"runs/s{seed}/logs/scalars/eval/tct_censored_normalized.csv"))}
        frames = checkpoint_frames(HERE / f"select_s{seed}.md")
        select = {f: mean_over_scenarios(rs) for f, rs in by_player(episodes(HERE / f"select_s{seed}.csv"), frames).items()}
        scored = fresh(seed)
        for f in frames:
            print(f"| {seed} | {f:,} | {train[f]:.3f} | {select[f]:.3f} | {scored.get(f, float('nan')):.3f} |")
        keys = [f for f in frames if f in scored]
        rho_t = stats.spearmanr([train[f] for f in keys], [scored[f] for f in keys]).statistic
        rho_s = stats.spearmanr([select[f] for f in keys], [scored[f] for f in keys]).statistic
        pick_t, pick_s = min(keys, key=train.get), min(keys, key=select.get)
        summary.append((seed, rho_t, rho_s, scored[pick_t], scored[pick_s], min(scored.values()), max(scored.values())))
    print("\n| seed | Spearman rho: training-time vs fresh | selection vs fresh | fresh of the training-time pick "
          "| of the selection pick | best on fresh | worst on fresh |")
    print("|---|---|---|---|---|---|---|")
    for seed, rho_t, rho_s, ft, fs, lo, hi in summary:
        print(f"| {seed} | {rho_t:+.2f} | {rho_s:+.2f} | {ft:.3f} | {fs:.3f} | {lo:.3f} | {hi:.3f} |")


if __name__ == "__main__":
    main([int(s) for s in sys.argv[1:]])
