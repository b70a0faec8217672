import math

import numpy as np
import pytest
from scipy import stats

from arl.envs.config import load_scenario
from arl.evaluation import Evaluation, episode_seeds, evaluate, run_episode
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
    for tct, ok, energy in ((100.0, 1, 10.0), (120.0, 1, 20.0), (float("nan"), 0, 30.0)):
        rows.append(
            {"method": "m", "episode": len(rows), "tct": tct, "success": ok, "time_limit": 300.0, "energy": energy,
             "conflicts": 1.0, "idle_fraction": 0.1, "utilization": 0.8, "decision_ms": 0.5, "blocks_placed": 5.0}
        )
    s = Evaluation("m", rows).summary()
    assert s["tct_mean"] == 110.0 and s["sr"] == pytest.approx(200 / 3)
    assert s["tct_censored_mean"] == pytest.approx((100 + 120 + 300) / 3)
    assert s["ec_mean"] == 20.0 and s["ec_std"] == 10.0
    assert censored_tct([5.0, float("nan")], [1, 0], [9.0, 9.0]) == [5.0, 9.0]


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
