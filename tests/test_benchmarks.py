"""The benchmark scripts run as documented (tiny budgets) and write the JSON fields the
side-by-side comparisons read."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run(script, *args, tmp_path):
    out = tmp_path / "out.json"
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), *args, "--output", str(out)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    return json.loads(out.read_text())


@pytest.mark.parametrize("encoder", ["mlp", "slots"])
def test_train_throughput_runs(tmp_path, encoder):
    row = run("train_throughput.py", "--env", "site_small", "--iterations", "2", "--steps-per-env", "8",
              "--updates-per-batch", "2", "--encoder", encoder, tmp_path=tmp_path)
    assert row["frames"] == 2 * 8 * 8 and row["frames_per_s"] > 0 and row["encoder"] == encoder
    assert {"sim", "policy", "buffer", "save", "update"} <= set(row["split_s"])


def test_env_throughput_runs_with_a_soak(tmp_path):
    data = run("env_throughput.py", "--scenarios", "site_small", "--batches", "2", "--seconds", "0.3",
               "--repeats", "1", "--soak", "55", "--soak-batch", "2", tmp_path=tmp_path)
    rows = data["rows"]
    assert {r["api"] for r in rows} == {"pettingzoo", "torchrl B=2"} and all(r["env_steps_per_s"] > 0 for r in rows)
    assert any(r["batch"] == 2 for r in rows)
    assert "soak" in data
    assert all(0 < r["pymunk_share"] < 1 for r in rows)  # RobotWorlds clocks pymunk inside the compiled substep


def test_side_by_side_summary_reads_the_recorded_run():
    """The summary of the recorded issue-9 side-by-side run gives the ratios the README quotes."""
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "side_by_side_summary.py"),
                          str(ROOT / "results" / "side_by_side_issue9")], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr[-2000:]
    ratios = {line.split()[1]: float(line.split()[-1]) for line in res.stdout.splitlines()}
    assert ratios["frames_per_s"] >= 2.0 and ratios["site_steps_per_s"] >= 2.0


def test_select_baseline_params_and_generalist_gap_run_on_the_smoke_suite(tmp_path):
    out = tmp_path / "sel"
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "select_baseline_params.py"), "--suite", "smoke",
                          "--episodes", "1", "--methods", "ptq,planner", "--output", str(out)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    data = json.loads((out / "selection.json").read_text())
    assert set(data["chosen"]) == {"ptq", "planner"} and set(data["chosen"]["planner"]) == {
        "replan_interval", "recharge_below", "recharge_when_idle"}
    assert len([r for r in data["runs"] if r["method"] == "planner"]) == 3 + 4 + 2

    from arl.cli import main

    suite = tmp_path / "suite"
    assert main(["benchmark", "suite=smoke", "algos=[ptq,greedy,random]", "eval.episodes=2", "eval.progress=false",
                 f"output={suite}"]) == 0
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "generalist_gap.py"), str(suite), "--method", "random"],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "| small_pair |" in res.stdout and "Goal:" in res.stdout and (suite / "gap_random.md").exists()

    alone = tmp_path / "alone"  # a further training seed's folder: the learned method only
    assert main(["benchmark", "suite=smoke", "algos=[random]", "eval.episodes=2", "eval.progress=false",
                 f"output={alone}"]) == 0
    gap = [sys.executable, str(ROOT / "benchmarks" / "generalist_gap.py"), str(alone), "--method", "random"]
    res = subprocess.run(gap, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 2 and "pass --classical FOLDER" in res.stderr and len(res.stderr.splitlines()) == 1
    res2 = subprocess.run(gap + ["--classical", str(suite)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res2.returncode == 0, res2.stderr[-2000:]
    assert res2.stdout.splitlines()[1:] == (suite / "gap_random.md").read_text().splitlines()[1:]


def test_status_occupancy_runs_on_the_smoke_suite(tmp_path):
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "status_occupancy.py"), "--suite", "smoke",
                          "--scenarios", "small", "--methods", "greedy,ptq", "--episodes", "1"],
                         capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    rows = json.loads(res.stdout.strip().splitlines()[-1])
    assert set(rows) == {"small/greedy", "small/ptq"}
    assert abs(sum(rows["small/greedy"]["status_share"].values()) - 1) < 1e-3
    for row in rows.values():  # NaN only where no recharge was chosen
        assert (row["recharges_per_episode"] == 0) == (row["battery_at_recharge"] != row["battery_at_recharge"])
        assert row["recharges_per_episode"] == 0 or 0 <= row["battery_at_recharge"] <= 1


def test_validate_checkpoints_compares_on_drawn_validation_scenarios(tmp_path, monkeypatch, capsys):
    import numpy as np

    from arl.envs.scenarios import TRAIN_SEEDS
    from arl.envs.generators import parse_spec

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from validate_checkpoints import per_scenario_table, validate

    sites, rows, episodes = validate("generalist_teams", [], ["greedy", "ptq"], scenarios=2, episodes=1, seed=3)
    again, rows_again, _ = validate("generalist_teams", [], ["greedy", "ptq"], scenarios=2, episodes=1, seed=3)
    assert [s.structure for s in sites] == [s.structure for s in again]
    np.testing.assert_equal(rows, rows_again)
    assert all(np.isfinite(r["tct_norm_ci_lo"]) for r in rows)  # drawn scenarios: an interval from one episode each
    assert all(parse_spec(s.structure)[1]["seed"] >= TRAIN_SEEDS[0] for s in sites)  # never the test split
    assert [r["method"] for r in rows] == ["greedy", "ptq"] and all(r["episodes"] == 2 for r in rows)
    assert all(np.isfinite(r["tct_norm_mean"]) and r["tct_norm_mean"] >= 1 for r in rows)
    assert rows[0]["vs_best_classical"] == "greedy" and rows[1]["vs_best_mean"] == rows[1]["tct_norm_mean"] - rows[0]["tct_norm_mean"]
    assert [(e["method"], e["scenario"]) for e in episodes] == [
        ("greedy", "scenario0"), ("ptq", "scenario0"), ("greedy", "scenario1"), ("ptq", "scenario1")]
    assert [e["structure"] for e in episodes[::2]] == [s.structure for s in sites]
    for method, row in zip(["greedy", "ptq"], rows):  # the aggregate is the mean of the per-scenario figures
        mine = [e["tct_censored_normalized"] for e in episodes if e["method"] == method]
        assert np.isclose(np.mean(mine), row["tct_norm_mean"])
    table = per_scenario_table(episodes).splitlines()
    assert len(table) == 4 and table[0].endswith("| greedy | ptq |") and sites[1].structure in table[3]
    from arl.cli import main

    run = tmp_path / "run"
    assert main(["train", "algo=iql_shared", "env=site10x100", "train.scenarios=generalist_teams", "env.obs.use_classes=true",
                 "train.n_envs=2", "train.steps_per_env=4", "train.iterations=1", "train.eval_episodes=1",
                 "train.eval_scenarios=1", "train.progress=false", "logger.wandb.mode=disabled", f"output={run}"]) == 0
    _, rows, _ = validate("generalist_teams", [run / "checkpoints" / "best.pt"], ["greedy"], scenarios=2, episodes=1, seed=3)
    assert [r["method"] for r in rows] == ["#0 iql_shared", "greedy"] and np.isfinite(rows[0]["vs_best_mean"])
    import validate_checkpoints

    out = tmp_path / "episodes.csv"
    monkeypatch.setattr(sys, "argv", ["validate_checkpoints.py", "--distribution", "generalist_teams", "--checkpoints",
                                      str(run / "checkpoints" / "best.pt"), "--methods", "greedy", "--scenarios", "2",
                                      "--episodes", "1", "--seed", "3", "--per-scenario", str(out)])
    validate_checkpoints.main()
    printed = capsys.readouterr().out
    with open(out) as fh:
        written = list(csv.DictReader(fh))
    assert [(r["method"], r["scenario"]) for r in written] == [
        ("#0 iql_shared", "scenario0"), ("greedy", "scenario0"), ("#0 iql_shared", "scenario1"), ("greedy", "scenario1")]
    assert "| scenario | structure | heavy | supply | #0 iql_shared | greedy |" in printed
    best, chosen = run / "checkpoints" / "best.pt", tmp_path / "selected.pt"
    monkeypatch.setattr(sys, "argv", ["validate_checkpoints.py", "--distribution", "generalist_teams", "--checkpoints",
                                      str(best), "--scenarios", "1", "--episodes", "1", "--seed", "3", "--select", str(chosen)])
    validate_checkpoints.main()
    assert chosen.read_bytes() == best.read_bytes() and f"selected {best} -> {chosen}" in capsys.readouterr().out
    with pytest.raises(SystemExit):  # an existing file is never overwritten
        validate_checkpoints.main()
    assert "--select: " in capsys.readouterr().err and chosen.read_bytes() == best.read_bytes()
    monkeypatch.setattr(sys, "argv", ["validate_checkpoints.py", "--distribution", "generalist_teams", "--checkpoints",
                                      str(best), "--fresh", "--select", str(tmp_path / "other.pt")])
    with pytest.raises(SystemExit):
        validate_checkpoints.main()
    assert "leave out --fresh" in capsys.readouterr().err and not (tmp_path / "other.pt").exists()
    monkeypatch.setattr(sys, "argv", [*sys.argv[:-3], "--select", str(tmp_path / "missing" / "other.pt")])
    with pytest.raises(SystemExit):
        validate_checkpoints.main()
    assert "--select: folder" in capsys.readouterr().err
    monkeypatch.setitem(validate_checkpoints.DECISION_SETS, "fresh40", (validate_checkpoints.ValidationSet(3, 2, 1),
                                                                         validate_checkpoints.ValidationSet(5, 1, 1)))
    monkeypatch.setattr(sys, "argv", ["validate_checkpoints.py", "--distribution", "generalist_teams", "--checkpoints",
                                      str(run / "checkpoints" / "best.pt"), "--methods", "greedy", "--fresh",
                                      "--per-scenario", str(out)])
    validate_checkpoints.main()
    printed = capsys.readouterr().out
    assert printed.startswith("== seed 3 2 x 1\n") and "== seed 5 1 x 1\n" in printed
    untimed = lambda rs: [{k: v for k, v in r.items() if k != "decision_ms"} for r in rs]  # noqa: E731
    with open(tmp_path / "episodes_3.csv") as fh:  # the first set is the one played above
        assert untimed(csv.DictReader(fh)) == untimed(written)
    with open(tmp_path / "episodes_5.csv") as fh:
        assert [(r["method"], r["scenario"]) for r in csv.DictReader(fh)] == [("#0 iql_shared", "scenario0"), ("greedy", "scenario0")]
    monkeypatch.setattr(sys, "argv", [*sys.argv, "--seed", "3"])
    with pytest.raises(SystemExit):
        validate_checkpoints.main()
    assert "--fresh: plays the decision set fresh40; leave out --scenarios, --episodes and --seed" in capsys.readouterr().err
    monkeypatch.setitem(validate_checkpoints.DECISION_SETS, "fresh96", (validate_checkpoints.ValidationSet(7, 1, 1),))
    named = ["validate_checkpoints.py", "--distribution", "generalist_teams", "--checkpoints", str(run / "checkpoints" / "best.pt"),
             "--per-scenario", str(out), "--fresh"]
    monkeypatch.setattr(sys, "argv", [*named, "fresh96"])  # a named set: its own seeds and files
    validate_checkpoints.main()
    assert capsys.readouterr().out.startswith("== seed 7 1 x 1\n") and (tmp_path / "episodes_7.csv").exists()
    monkeypatch.setattr(sys, "argv", [*named, "fresh7"])
    with pytest.raises(SystemExit):
        validate_checkpoints.main()
    assert "argument --fresh: invalid choice: 'fresh7' (choose from" in capsys.readouterr().err
    monkeypatch.setattr(sys, "argv", ["validate_checkpoints.py", "--distribution", "generalist_teams", "--checkpoints",
                                      str(run / "checkpoints" / "best.pt"), "--methods", "greedy", "--scenarios", "2",
                                      "--episodes", "1", "--seed", "3", "--per-scenario", str(tmp_path / "missing" / "episodes.csv")])
    with pytest.raises(SystemExit):
        validate_checkpoints.main()
    assert "--per-scenario: folder" in capsys.readouterr().err
    from arl.envs.scenarios import load_scenario_distribution

    chosen = load_scenario_distribution("generalist").variants[4]
    heavy, _, _ = validate("generalist", [], ["greedy"], scenarios=2, episodes=1, seed=3, variants=[4])
    assert [(s.fleet.n_heavy, s.blocks.heavy_mass) for s in heavy] == [
        (chosen["fleet"]["n_heavy"], chosen["blocks"]["heavy_mass"])] * 2
    monkeypatch.setattr(sys, "argv", [*sys.argv[:-2], "--variants", "99"])
    with pytest.raises(SystemExit):
        validate_checkpoints.main()
    assert "variants: distinct indices into the" in capsys.readouterr().err


def test_the_decision_sets_draw_with_seeds_no_training_or_selection_uses():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from validate_checkpoints import DECISION_SETS

    from arl.train import TrainConfig

    seeds = [v.seed for sets in DECISION_SETS.values() for v in sets]
    used = {TrainConfig().eval_seed, 50_000}  # training-time validation; the selection set of checkpoint_selection
    assert len(set(seeds)) == len(seeds) and not used & set(seeds)


def test_select_copies_the_checkpoint_with_the_lowest_mean(tmp_path):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from validate_checkpoints import select

    paths = [tmp_path / "a.pt", tmp_path / "b.pt", tmp_path / "c.pt"]
    for i, path in enumerate(paths):
        path.write_bytes(bytes([i]))
    rows = [{"method": "#0 iql", "tct_norm_mean": 2.0}, {"method": "#1 iql", "tct_norm_mean": 1.5},
            {"method": "#2 iql", "tct_norm_mean": 1.7}, {"method": "greedy", "tct_norm_mean": 1.0}]  # classical rows never chosen
    assert select(paths, rows, tmp_path / "out.pt") == paths[1] and (tmp_path / "out.pt").read_bytes() == bytes([1])
    with pytest.raises(FileExistsError):  # never over a file that is there
        select(paths, rows, tmp_path / "out.pt")
    assert (tmp_path / "out.pt").read_bytes() == bytes([1])
    many = [tmp_path / f"{i}.pt" for i in range(11)]
    for i, path in enumerate(many):
        path.write_bytes(bytes([i]))
    rows = [{"method": f"#{i} iql", "tct_norm_mean": 2.0 - (i == 10)} for i in range(11)]  # #10, not #1
    assert select(many, rows, tmp_path / "ten.pt") == many[10]


def test_trace_episode_follows_the_heavy_carriers(monkeypatch, capsys):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import trace_episode
    from trace_episode import trace

    monkeypatch.setattr(sys, "argv", ["trace_episode.py", "--distribution", "generalist", "--scenario", "0",
                                      "--episode", "0", "--player", "greedy", "--variants", "4,4"])
    with pytest.raises(SystemExit):
        trace_episode.main()
    assert "variants: distinct indices into the" in capsys.readouterr().err

    t = trace("generalist", 10000, 4, 2, 0, "greedy")  # validation scenario 2 has two heavy carriers
    assert len(t.heavy) == 2 and t.metrics["blocks_placed"] > 0
    heavy_taken = [block for r in t.heavy for _, block, heavy in t.taken[r] if heavy]
    assert len(heavy_taken) == len(set(heavy_taken)) > 0  # each heavy block carried once, and only by a heavy carrier
    for r in t.heavy:
        times = [time for time, _, _ in t.taken[r]]
        assert times == sorted(times)
    assert all(b == -1 for b in t.end_task) or not t.metrics["success"]
