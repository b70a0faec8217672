"""Scenario suites (issue 10 §3): loading, the aggregate and its bootstrap CI, leverage, and the
command line."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from arl.cli import main
from arl.envs.config import ConfigError
from arl.envs.generators import parse_spec
from arl.envs.scenarios import TRAIN_SEEDS
from arl.envs.site import Site
from arl.evaluation import Evaluation
from arl.suite import aggregate, leverage, load_suite, read_suite, suite_names

ROOT = Path(__file__).resolve().parent.parent


def _evaluation(method, tct, bound=100.0, limit=300.0, energy=50_000.0):
    rows = [{"tct": t, "success": t < limit, "time_limit": limit, "lower_bound": bound, "energy": energy,
             "method": method} for t in tct]
    return Evaluation(method, rows)


def test_shipped_suites_load_and_the_main_one_has_at_least_eight_scenarios():
    assert {"smoke", "allocation", "unseen"} <= set(suite_names())
    unseen = load_suite("unseen")
    assert unseen.params == load_suite("allocation").params and unseen.params["cbba"]["bundle_length"] == 2
    for scenario in unseen.scenarios + load_suite("allocation").scenarios:
        Site(scenario.site)
        if "seed:" in scenario.site.structure:  # a generated test structure: a seed training never draws
            assert parse_spec(scenario.site.structure)[1]["seed"] < TRAIN_SEEDS[0]
    suite = load_suite("allocation")
    assert len(suite.scenarios) >= 8 and suite.scenarios[0].site.name == "paper"
    assert len({s.name for s in suite.scenarios}) == len(suite.scenarios)
    assert all(s.doc for s in suite.scenarios)
    for scenario in suite.scenarios:  # every layout can be built (e.g. the arm reaches every block)
        Site(scenario.site)


def test_no_generated_test_structure_is_among_many_training_draws():
    import hashlib

    from arl.envs.generators import load_distribution
    from arl.envs.structure import load_structure

    def cells(name):
        st = load_structure(name)
        return hashlib.md5(np.ascontiguousarray(st.cells[np.lexsort(st.cells.T)]).tobytes()).hexdigest()

    tests = {cells(s.site.structure): s.name for suite in ("allocation", "unseen") for s in load_suite(suite).scenarios
             if "seed:" in s.site.structure}
    dist, rng = load_distribution("train"), np.random.default_rng(0)
    drawn = {cells(dist.sample(rng, seeds=TRAIN_SEEDS)) for _ in range(4000)}
    assert not drawn & set(tests), [tests[k] for k in drawn & set(tests)]


def test_suite_params_replace_the_methods_defaults(tmp_path, monkeypatch):
    import arl.cli

    seen = []
    real = arl.cli.evaluate
    monkeypatch.setattr(arl.cli, "evaluate", lambda site, name, make, *a, **k: seen.append(make()) or real(site, name, make, *a, **k))
    path = tmp_path / "s.yaml"
    path.write_text("name: s\nscenarios:\n  a: {env: site_small}\nparams:\n  greedy: {recharge_below: 0.35}\n")
    assert load_suite(path).params == {"greedy": {"recharge_below": 0.35}}
    out = tmp_path / "out"
    assert main(["benchmark", "suite=smoke", "algos=[ptq,greedy]", "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    chosen = {type(p).__name__: p.cfg.recharge_below for p in seen}
    assert chosen == {"PTQPolicy": 0.2, "GreedyPolicy": 0.1}  # smoke's params set greedy's; ptq keeps its default
    assert json.loads((out / "suite.json").read_text())["params"] == {"greedy": {"recharge_below": 0.1}}


def test_command_line_obs_and_faults_apply_to_every_scenario():
    suite = load_suite("smoke", obs={"use_classes": True}, faults={"comm_dropout": 0.3})
    assert all(s.site.obs.use_classes and s.site.faults.comm_dropout == 0.3 for s in suite.scenarios)
    assert all(s.site.faults.downtime_fraction == 0.0 for s in suite.scenarios)  # replaced, not merged
    assert load_suite("smoke").scenarios[1].site.faults.downtime_fraction == 0.1


def test_bad_suites_get_one_line_naming_the_place(tmp_path):
    with pytest.raises(ConfigError, match="suite: 'nope' unknown"):
        load_suite("nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenarios:\n  a: {env: site_small, obs: {use_local: false}}\n")
    with pytest.raises(ConfigError, match="scenarios.a.obs: not allowed"):
        load_suite(bad)
    bad.write_text("scenarios:\n  a: {env: site_small, n_robots: 0}\n")
    with pytest.raises(ConfigError, match="scenarios.a: env.n_robots"):
        load_suite(bad)
    bad.write_text("scenarios:\n  a: {env: site_small}\nparams:\n  greedy: {bundle_length: 2}\n")
    with pytest.raises(ConfigError, match="params.greedy"):
        load_suite(bad)
    bad.write_text("scenarios: {}\n")
    with pytest.raises(ConfigError, match="non-empty 'scenarios'"):
        load_suite(bad)


def test_aggregate_weighs_scenarios_equally_and_its_ci_covers_the_mean():
    results = {
        "a": [_evaluation("x", [110.0, 130.0]), _evaluation("y", [150.0, 150.0])],
        "b": [_evaluation("x", [200.0] * 6, bound=50.0), _evaluation("y", [400.0] * 6, bound=50.0, limit=300.0)],
    }
    rows = {r["method"]: r for r in aggregate(results, n_boot=2000)}
    assert rows["x"]["tct_norm_mean"] == pytest.approx((1.2 + 4.0) / 2)
    assert rows["y"]["tct_norm_mean"] == pytest.approx((1.5 + 6.0) / 2)  # the failed episodes count at the limit
    assert rows["y"]["sr"] == pytest.approx(50.0)
    x = rows["x"]
    assert x["tct_norm_ci_lo"] < x["tct_norm_mean"] < x["tct_norm_ci_hi"]
    assert x["tct_norm_ci_lo"] >= (1.1 + 4.0) / 2 - 1e-9 and x["tct_norm_ci_hi"] <= (1.3 + 4.0) / 2 + 1e-9
    assert rows["y"]["tct_norm_ci_lo"] == rows["y"]["tct_norm_ci_hi"]  # no spread, no interval
    assert x["ec_mean"] == pytest.approx(50.0)
    assert "vs_best_classical" not in x  # x and y are not classical methods


def test_aggregate_gives_the_paired_difference_to_the_best_classical_method():
    results = {"a": [_evaluation("greedy", [150.0, 160.0, 170.0]), _evaluation("iql", [140.0, 150.0, 160.0]),
                     _evaluation("ptq", [200.0, 210.0, 230.0])]}
    rows = {r["method"]: r for r in aggregate(results, n_boot=500)}
    assert rows["iql"]["vs_best_classical"] == "greedy"  # ptq is the reference rule, not a classical optimizer
    assert rows["iql"]["vs_best_mean"] == pytest.approx(-0.1)
    assert rows["iql"]["vs_best_ci_lo"] == pytest.approx(-0.1) == pytest.approx(rows["iql"]["vs_best_ci_hi"])  # paired: no spread
    assert rows["greedy"]["vs_best_mean"] == 0.0 and rows["ptq"]["vs_best_ci_lo"] > 0.3


def test_aggregate_gives_no_interval_from_one_episode_per_scenario():
    results = {"a": [_evaluation("greedy", [150.0]), _evaluation("iql", [140.0])],
               "b": [_evaluation("greedy", [170.0, 160.0]), _evaluation("iql", [150.0, 190.0])]}
    rows = {r["method"]: r for r in aggregate(results, n_boot=200)}
    assert rows["iql"]["tct_norm_mean"] == pytest.approx(np.mean([140.0, 170.0]) / 100)
    for key in ("tct_norm_ci_lo", "tct_norm_ci_hi", "ec_ci_lo", "ec_ci_hi", "vs_best_ci_lo", "vs_best_ci_hi"):
        assert np.isnan(rows["iql"][key]), key
    assert np.isfinite(rows["iql"]["vs_best_mean"])
    from arl.suite import interval

    assert interval(rows["iql"]["tct_norm_ci_lo"], rows["iql"]["tct_norm_ci_hi"]) == "[n/a]"
    assert interval(1.0, 2.25, ".1f") == "[1.0, 2.2]" and interval(-0.1, 0.2, "+.2f") == "[-0.10, +0.20]"


def test_aggregate_of_drawn_scenarios_resamples_the_scenarios():
    results = {f"s{i}": [_evaluation("greedy", [100.0 + 10 * i]), _evaluation("iql", [100.0 + 12 * i])] for i in range(6)}
    drawn = {r["method"]: r for r in aggregate(results, n_boot=2000, drawn=True)}
    iql = drawn["iql"]
    assert iql["tct_norm_mean"] == pytest.approx(1.3)  # same means as a fixed suite
    assert 1.0 <= iql["tct_norm_ci_lo"] < 1.3 < iql["tct_norm_ci_hi"] <= 1.6  # one episode each: the spread is the scenarios'
    assert iql["vs_best_mean"] == pytest.approx(0.05)
    assert 0 <= iql["vs_best_ci_lo"] < 0.05 < iql["vs_best_ci_hi"] <= 0.1
    fixed = {r["method"]: r for r in aggregate(results, n_boot=2000)}
    assert np.isnan(fixed["iql"]["tct_norm_ci_lo"]) and fixed["iql"]["tct_norm_mean"] == iql["tct_norm_mean"]
    one = {r["method"]: r for r in aggregate({"s0": results["s1"]}, n_boot=100, drawn=True)}
    assert np.isnan(one["iql"]["tct_norm_ci_lo"]) and np.isnan(one["iql"]["vs_best_ci_hi"])  # one scenario: no spread to draw


def test_aggregate_refuses_scenarios_with_other_methods():
    results = {
        "a": [_evaluation("x", [110.0, 130.0]), _evaluation("y", [150.0, 150.0])],
        "b": [_evaluation("x", [200.0] * 6, bound=50.0)],
    }
    with pytest.raises(ValueError, match="differ"):
        aggregate(results)


def test_leverage_compares_ptq_with_the_best_classical_method():
    summaries = [{"method": m, "tct_censored_mean": t, "lower_bound": 100.0}
                 for m, t in (("ptq", 200.0), ("greedy", 160.0), ("planner", 150.0), ("random", 100.0))]
    lev = leverage(summaries)
    assert lev["best_classical"] == "planner"  # random is not a classical allocation method
    assert lev["ptq_gap"] == pytest.approx(0.25) and lev["bound_gap"] == pytest.approx(0.5)


def test_benchmark_suite_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "suite"
    code = main(["benchmark", "suite=smoke", "algos=[ptq,greedy]", "eval.episodes=2", "eval.progress=false", f"output={out}"])
    assert code == 0
    data = json.loads((out / "suite.json").read_text())
    assert [r["method"] for r in data["aggregate"]] == ["ptq", "greedy"]
    assert set(data["leverage"]) == {"small", "small_dynamic", "small_pair"} and data["left_out"] == {}
    for name in ("small", "small_dynamic"):
        metrics = json.loads((out / name / "metrics.json").read_text())
        assert metrics["scenario"] == name and (out / name / "table.md").exists()
    seeds = [[row["seed"] for row in csv.DictReader(open(out / n / "episodes.csv"))] for n in ("small", "small_dynamic")]
    assert seeds[0] == seeds[1] and len(seeds[0]) == 4  # same episode seeds on every scenario
    assert data["aggregate"][0]["scenarios"] == 3
    suite, results = read_suite(out)
    assert suite == data and list(results) == ["small", "small_dynamic", "small_pair"]
    assert [[e.method for e in evaluations] for evaluations in results.values()] == [["ptq", "greedy"]] * 3
    assert [r["seed"] for r in results["small"][1].rows] == [float(s) for s in seeds[0][2:]]
    with pytest.raises(FileNotFoundError, match="no suite.json"):
        read_suite(out / "small")


def test_an_interrupted_suite_resumes_where_it_stopped_and_gives_the_same_aggregate(tmp_path, capsys, monkeypatch):
    args = ["benchmark", "suite=smoke", "algos=[ptq,greedy]", "eval.episodes=2", "eval.progress=false"]
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert main([*args, f"output={full}"]) == 0
    assert main([*args, f"output={cut}"]) == 0
    (cut / "suite.json").unlink()
    for name in ("small_dynamic", "small_pair"):  # as if stopped during small_dynamic
        for f in (cut / name).iterdir():
            f.unlink()
    (cut / "small_dynamic" / "metrics.json").write_text('{"scenario": "small_dynamic", "methods": [{"method": "ptq", "episodes": 1}]}')
    played = []
    import arl.cli as cli
    real = cli.evaluate
    monkeypatch.setattr(cli, "evaluate", lambda site, name, *a: played.append((site.name, name)) or real(site, name, *a))
    assert main([*args, f"resume={cut}"]) == 0
    assert played == [(s, m) for s in ("small_dynamic", "small_pair") for m in ("ptq", "greedy")]  # small is read back
    assert json.loads((cut / "suite.json").read_text())["aggregate"] == json.loads((full / "suite.json").read_text())["aggregate"]
    capsys.readouterr()
    assert main(["benchmark", "suite=smoke", "algos=[ptq,greedy]", "eval.episodes=3", "eval.progress=false", f"resume={cut}"]) == 2
    assert "resume: eval differs" in capsys.readouterr().err
    assert main(["benchmark", "env=site_small", "algos=[ptq]", f"resume={cut}"]) == 2
    assert "resume: continues an interrupted suite or sweep" in capsys.readouterr().err
    assert main([*args, f"resume={tmp_path / 'none'}"]) == 2
    assert "config.yaml not found" in capsys.readouterr().err


def test_a_learned_method_skips_the_scenarios_of_another_team_size(tmp_path):
    run = tmp_path / "run"
    assert main(["train", "algo=iql", "env=site_small", "train.n_envs=2", "train.steps_per_env=8", "train.iterations=2",
                 "train.eval_every=2", "train.eval_episodes=1", "train.progress=false", "logger.wandb.mode=disabled",
                 f"output={run}"]) == 0
    out = tmp_path / "suite"
    assert main(["benchmark", "suite=smoke", "algos=[greedy,iql]", f"checkpoint={run}/checkpoints/best.pt",
                 "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    data = json.loads((out / "suite.json").read_text())
    assert list(data["left_out"]) == ["small_pair"] and "3 independent networks" in data["left_out"]["small_pair"]
    assert [r["method"] for r in data["aggregate"]] == ["greedy", "iql"] and data["aggregate"][0]["scenarios"] == 2
    assert [m["method"] for m in json.loads((out / "small_pair" / "metrics.json").read_text())["methods"]] == ["greedy"]
    assert "left out of the aggregate" in (out / "suite.md").read_text()
    assert [e.method for e in read_suite(out)[1]["small_pair"]] == ["greedy"]  # read back with the methods that played
    alone = tmp_path / "alone"  # only the learned method: the skipped scenario has no results at all
    assert main(["benchmark", "suite=smoke", "algos=[iql]", f"checkpoint={run}/checkpoints/best.pt",
                 "eval.episodes=1", "eval.progress=false", f"output={alone}"]) == 0
    assert not (alone / "small_pair").exists() and "small_pair" in json.loads((alone / "suite.json").read_text())["left_out"]
    table = (alone / "suite.md").read_text()  # no PTQ or classical method: their leverage columns say so
    assert "nan" not in table and "| small | " in table and "| n/a | n/a | n/a | n/a |" in table
    assert "(PTQ − best) / PTQ" in (out / "suite.md").read_text()


def test_suite_with_a_structure_or_outside_benchmark_is_refused(capsys):
    assert main(["benchmark", "suite=smoke", "structure=pyramid7"]) == 2
    assert "structure:" in capsys.readouterr().err
    assert main(["evaluate", "suite=smoke"]) == 2
    assert "only arl benchmark" in capsys.readouterr().err
    assert main(["benchmark", "suite=nope"]) == 2
    assert "suite: 'nope' unknown" in capsys.readouterr().err



@pytest.mark.parametrize("suite, record", [("allocation", "selection.json"), ("teams", "teams/selection.json")])
def test_each_suite_runs_the_baseline_parameters_selected_on_its_own_seeds(suite, record):
    chosen = json.loads((ROOT / "results" / "baseline_params" / record).read_text())
    assert chosen["suite"] == suite and chosen["seed"] != 0  # selection seeds, not the reported eval.seed 0
    assert load_suite(suite).params == chosen["chosen"]


@pytest.mark.parametrize("name", suite_names())
def test_every_scenario_of_every_shipped_suite_builds(name):
    suite = load_suite(name)
    assert suite.doc and all(s.doc for s in suite.scenarios)
    for scenario in suite.scenarios:
        Site(scenario.site)


def test_the_scalability_grid_is_robots_by_blocks_with_the_site_scaled_by_the_structure():
    suite = load_suite("scalability")
    grid = {(s.site.n_robots, Site(s.site).structure.n_blocks): s.site for s in suite.scenarios}
    assert set(grid) == {(n, b) for n in (5, 10, 20, 50) for b in (50, 100, 300, 1000)}
    for blocks in (50, 100, 300, 1000):  # the team size changes nothing else
        layouts = [(grid[n, blocks].site, grid[n, blocks].robot, grid[n, blocks].structure) for n in (5, 10, 20, 50)]
        assert all(layout == layouts[0] for layout in layouts)
    assert grid[5, 50].site.size < grid[5, 300].site.size < grid[5, 1000].site.size
    assert suite.params == load_suite("teams").params


def test_params_gives_a_benchmark_outside_the_suite_the_parameters_chosen_for_it(capsys):
    from arl.cli import _compose, build_job

    job = build_job("benchmark", _compose(["env=site_small", "algos=[lookahead,cbba,random]", "params=allocation"]))
    chosen = load_suite("allocation").params
    algos = dict(job.algos)
    assert algos["lookahead"]["horizon"] == chosen["lookahead"]["horizon"] == 10.0
    assert {k: algos["cbba"][k] for k in chosen["cbba"]} == chosen["cbba"]
    assert dict(build_job("benchmark", _compose(["env=site_small", "algos=[lookahead]"])).algos)["lookahead"]["horizon"] == 20.0
    for bad, message in ((["params=nope"], "params: suite: 'nope' unknown"),
                         (["params=allocation", "suite=smoke"], "params: a suite brings its own")):
        assert main(["benchmark", "env=site_small", "algos=[lookahead]", *bad]) == 2
        assert message in capsys.readouterr().err


@pytest.mark.parametrize("name, other, lowest_seed, split", [("validation", "selection", 500, "validation"),
                                                              ("selection", "validation", 600, "selection")])
def test_a_twin_suite_twins_every_test_scenario_on_structures_of_its_own(name, other, lowest_seed, split):
    from arl.envs.config import config_to_dict
    from arl.envs.structure import load_structure

    def fields(site):  # what a twin shares with its test scenario: everything but structure and name
        return {k: v for k, v in config_to_dict(site).items() if k not in ("structure", "name")}

    def cells(structure):
        return structure.cells[np.lexsort(structure.cells.T)].tobytes()

    tests = {f"{prefix}_{s.name}": s.site for prefix, suite in (("a", "allocation"), ("u", "unseen"))
             for s in load_suite(suite).scenarios}
    twins = load_suite(name)
    assert twins.params == load_suite("allocation").params and twins.split == split
    assert sorted(s.name for s in twins.scenarios) == sorted(tests)
    taken = {cells(load_structure(site.structure)) for site in tests.values()}
    taken |= {cells(load_structure(s.site.structure)) for s in load_suite(other).scenarios}
    for scenario in twins.scenarios:
        twin = tests[scenario.name]
        assert fields(scenario.site) == fields(twin), scenario.name
        structure = load_structure(scenario.site.structure)
        assert cells(structure) not in taken, scenario.name
        if "seed:" in scenario.site.structure:  # seeded: a held-out seed, of about the test structure's size
            assert lowest_seed <= parse_spec(scenario.site.structure)[1]["seed"] < TRAIN_SEEDS[0]
            size = len(load_structure(twin.structure).cells)
            assert abs(len(structure.cells) - size) <= 0.15 * size, scenario.name
        Site(scenario.site)
