import csv
import json
import math

import numpy as np
import pytest
from scipy import stats

from arl.envs.config import load_scenario
from arl.envs.site import Site
from arl.evaluation import Evaluation, episode_seeds, evaluate, markdown_table, run_episode, write_results
from arl.plots import bar_chart
from arl.registry import make_policy
from arl.stats import censored_tct, mean_std_ci


def test_mean_std_ci_by_hand():
    m, s, h = mean_std_ci([1.0, 2.0, 3.0, 4.0])
    assert m == 2.5 and s == pytest.approx(math.sqrt(5 / 3))
    assert h == pytest.approx(stats.t.ppf(0.975, 3) * math.sqrt(5 / 3) / 2)
    assert mean_std_ci([7.0]) == (7.0, 0.0, 0.0)
    assert all(math.isnan(x) for x in mean_std_ci([]))
    assert mean_std_ci([1.0, float("nan"), 3.0])[0] == 2.0


def test_summary_of_hand_made_episodes():
    rows = []
    for tct, ok, energy, success in ((100.0, 1, 10.0, 1.0), (120.0, 1, 20.0, 0.8), (float("nan"), 0, 30.0, float("nan"))):
        rows.append(
            {"method": "m", "episode": len(rows), "tct": tct, "success": ok, "time_limit": 300.0, "energy": energy,
             "conflicts": 1.0, "idle_fraction": 0.1, "utilization": 0.8, "decision_ms": 0.5, "blocks_placed": 5.0,
             "lower_bound": 50.0, "tct_normalized": tct / 50.0, "task_success": success, "claims": 5.0,
             "tasks_completed": 4.0, "tasks_lost_fault": 1.0, "tasks_lost_give_up": 0.0, "tasks_held": float(len(rows))}
        )
    s = Evaluation("m", rows).summary()
    assert s["tct_mean"] == 110.0 and s["sr"] == pytest.approx(200 / 3)
    assert s["tct_censored_mean"] == pytest.approx((100 + 120 + 300) / 3)
    assert s["ec_mean"] == 20.0 and s["ec_std"] == 10.0
    assert censored_tct([5.0, float("nan")], [1, 0], [9.0, 9.0]) == [5.0, 9.0]
    assert s["lower_bound"] == 50.0 and s["tct_normalized_mean"] == pytest.approx(2.2)
    assert s["tct_censored_normalized_mean"] == pytest.approx((2 + 2.4 + 6) / 3)
    assert s["task_success_mean"] == pytest.approx(0.9)  # the episode without claims (NaN) left out
    assert s["tasks_held_mean"] == 1.0 and s["tasks_lost_fault_mean"] == 1.0 and s["claims_mean"] == 5.0


def test_harness_writes_task_success_and_normalized_tct(tmp_path):
    cfg = load_scenario("site_small", faults={"downtime_fraction": 0.3, "permanent_fraction": 0.2})
    evals = [evaluate(cfg, m, lambda m=m: make_policy(m), 2, seed=1, progress=False) for m in ("ptq", "greedy")]
    result = write_results(tmp_path, evals, cfg.name)
    bound = Site(cfg).scenario.completion_lower_bound()
    methods = json.loads((tmp_path / "metrics.json").read_text())["methods"]
    for s, e in zip(methods, evals):
        assert s["lower_bound"] == bound
        assert s["tct_censored_normalized_mean"] == pytest.approx(s["tct_censored_mean"] / bound)
        assert s["task_success_mean"] == pytest.approx(np.mean([r["tasks_completed"] / r["claims"] for r in e.rows]))
        for key in ("tct_normalized", "task_success", "claims", "tasks_lost_fault", "tasks_lost_give_up", "tasks_held"):
            assert {f"{key}_mean", f"{key}_std", f"{key}_ci95"} <= set(s), key
        assert {"tct_mean", "tct_censored_mean", "ec_mean", "sr", "conflicts_mean"} <= set(s)  # old keys stay
    with open(tmp_path / "episodes.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4 and {"lower_bound", "tct_normalized", "claims", "task_success", "tasks_held"} <= set(rows[0])
    for r in rows:
        lost = sum(float(r[k]) for k in ("tasks_completed", "tasks_lost_fault", "tasks_lost_give_up", "tasks_held"))
        assert float(r["claims"]) == lost
    table = (tmp_path / "table.md").read_text()
    assert table.strip() == result["table"] and "| norm. TCT | norm. censored TCT |" in table
    assert f"({bound:.1f} s)" in table and "| task success (%) | tasks lost (fault / give-up / held) |" in table
    ptq = methods[0]
    assert f"{100 * ptq['task_success_mean']:.1f} ± {100 * ptq['task_success_std']:.1f}" in table
    bar_chart(result["summaries"], tmp_path / "benchmark.png")
    assert (tmp_path / "benchmark.png").stat().st_size > 0


def test_summaries_recorded_before_task_success_still_render(tmp_path):
    """results/ holds metrics.json files written before these metrics existed."""
    new = ("tct_normalized", "tct_censored_normalized", "task_success", "claims", "tasks_", "lower_bound")
    s = evaluate(load_scenario("site_small"), "ptq", lambda: make_policy("ptq"), 1, seed=0, progress=False).summary()
    old = [{k: v for k, v in s.items() if not k.startswith(new)}]
    table = markdown_table(old, "old")
    assert "lower bound (n/a s)" in table and "| n/a | n/a |" in table and "| n/a / n/a / n/a |" in table
    assert f"{s['tct_mean']:.1f} ± 0.0" in table
    bar_chart(old, tmp_path / "old.png")
    assert (tmp_path / "old.png").stat().st_size > 0


def test_same_seed_same_metrics_and_seeds_are_fixed():
    cfg = load_scenario("site_small", faults={"downtime_fraction": 0.2})
    a = evaluate(cfg, "auction", lambda: make_policy("auction"), 3, seed=4, progress=False)
    b = evaluate(cfg, "auction", lambda: make_policy("auction"), 3, seed=4, progress=False)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "decision_ms"} for r in rows]  # noqa: E731
    assert strip(a.rows) == strip(b.rows)
    assert episode_seeds(4, 3) == episode_seeds(4, 5)[:3] and episode_seeds(4, 3) != episode_seeds(5, 3)


def test_every_method_sees_identical_episodes():
    from arl.envs.core import EnvCore

    cfg = load_scenario("site_small", faults={"downtime_fraction": 0.2, "permanent_fraction": 0.34})
    seen = {}
    for name in ("ptq", "random"):
        core = EnvCore(cfg)
        starts = []
        for seed in episode_seeds(0, 3):
            core.reset(seed)
            starts.append((core.site.state.pos.copy(), core.site.faults.events()))
            run_episode(core, make_policy(name), seed)
        seen[name] = starts
    for (pos_a, faults_a), (pos_b, faults_b) in zip(seen["ptq"], seen["random"]):
        assert np.array_equal(pos_a, pos_b) and faults_a == faults_b
