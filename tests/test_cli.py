import json
import subprocess
import sys

import pytest
import yaml


def arl(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "arl", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def test_evaluate_writes_table_metrics_episodes_and_config(tmp_path):
    out = tmp_path / "ev"
    res = arl("evaluate", "algo=planner", "env=site_small", "failures=downtime20", "eval.episodes=2", f"output={out}")
    assert res.returncode == 0, res.stderr
    assert "| planner |" in res.stdout
    metrics = json.loads((out / "metrics.json").read_text())["methods"][0]
    for key in ("method", "episodes", "tct_mean", "tct_std", "tct_ci95", "ec_mean", "ec_std", "ec_ci95", "sr", "decision_ms_mean"):
        assert key in metrics
    assert metrics["episodes"] == 2 and "policy_solve_ms_mean" in metrics
    assert len((out / "episodes.csv").read_text().strip().splitlines()) == 3
    cfg = yaml.safe_load((out / "config.yaml").read_text())
    assert cfg["failures"]["downtime_fraction"] == 0.2 and cfg["algo"]["name"] == "planner"
    host = [json.loads(line) for line in (out / "machines.jsonl").read_text().splitlines()]
    assert len(host) == 1 and host[0]["packages"]["torch"] and host[0]["python"].startswith("3.")


def test_every_start_appends_its_host(tmp_path):
    from arl.provenance import SIMD_FLAGS, machine_record, record_machine

    record_machine(tmp_path)
    record_machine(tmp_path)  # a resumed run keeps the first host's line
    lines = [json.loads(line) for line in (tmp_path / "machines.jsonl").read_text().splitlines()]
    assert len(lines) == 2 and set(lines[0]) == {"time", "python", "platform", "cpu", "simd", "packages"}
    assert set(lines[0]["simd"]) <= set(SIMD_FLAGS) and lines[0]["packages"]["numpy"]
    assert machine_record()["packages"].keys() == lines[1]["packages"].keys()


def test_benchmark_writes_chart_and_render_writes_gif(tmp_path):
    out = tmp_path / "bench"
    res = arl("benchmark", "env=site_small", "algos=[ptq,random]", "eval.episodes=2", f"output={out}")
    assert res.returncode == 0, res.stderr
    assert (out / "benchmark.png").stat().st_size > 0
    assert [m["method"] for m in json.loads((out / "metrics.json").read_text())["methods"]] == ["ptq", "random"]
    gif = tmp_path / "ep.gif"
    res = arl("render", "algo=greedy", "env=site_small", f"output={gif}")
    assert res.returncode == 0 and gif.stat().st_size > 0


@pytest.mark.parametrize("value", ["gen:towers", "gen:towers/seed:2/count:4"])
def test_structure_by_generator_spec(tmp_path, value):
    out = tmp_path / "gen"
    res = arl("evaluate", "algo=greedy", "env=site_small", f"structure={value}", "eval.episodes=1", f"output={out}")
    assert res.returncode == 0, res.stderr
    structure = yaml.safe_load((out / "config.yaml").read_text())["env"]["structure"]
    assert structure == value


def test_structure_by_path_and_multirun(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(yaml.safe_dump({"name": "mine", "layers": ["##\n##", "#.\n.."]}))
    out = tmp_path / "multi"
    res = arl("evaluate", "-m", "env=site_small", f"structure={path}", "eval.episodes=1", "eval.seed=0,1", f"output={out}", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    for job in ("0", "1"):
        assert json.loads((out / job / "metrics.json").read_text())["methods"][0]["episodes"] == 1
    assert yaml.safe_load((out / "1" / "config.yaml").read_text())["eval"]["seed"] == 1
    assert (out / "multirun.yaml").exists() and not (tmp_path / "multirun.yaml").exists()


@pytest.mark.parametrize(
    "args,message",
    [
        (["algo=nope"], "algo: 'nope' unknown (allowed: auction, cbba, greedy, iql, iql_shared, lookahead, planner, ptq, qmix, random, vdn)"),
        (["env=moon"], "env: 'moon' unknown (allowed: site10x100, site50x1000, site_small)"),
        (["failures=meteor"], "failures: 'meteor' unknown (allowed: combined, comm_dropout, downtime10"),
        (["structure=dome"], "structure: 'dome' unknown (allowed: box10x10x10"),
        (["structure=/no/such.yaml"], "/no/such.yaml: file not found"),
        (["failures.downtime_fraction=1.0"], "failures.downtime_fraction: must be in [0, 1), got 1.0"),
        (["env.n_robots=-3"], "env.n_robots: must be >= 1, got -3"),
        (["env.decision.n_candidates=0"], "env.decision.n_candidates: must be >= 1"),
        (["eval.episodes=0"], "eval.episodes: must be an integer >= 1, got 0"),
        (["algo=planner", "algo.replan_interval=-1"], "algo.replan_interval: must be in [0.0, inf], got -1"),
        (["algo.recharge_below=2"], "algo.recharge_below: must be in [0.0, 1.0], got 2"),
        (["nokey=3"], "bad override: Could not override 'nokey'"),
    ],
)
def test_bad_config_is_one_clear_line(tmp_path, args, message):
    res = arl("evaluate", *args, f"output={tmp_path / 'x'}")
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], res.stderr
    assert not (tmp_path / "x").exists()


def test_benchmark_unknown_method_and_no_overwrite(tmp_path):
    res = arl("benchmark", "algos=[ptq,oracle]", f"output={tmp_path / 'b'}")
    assert res.returncode == 2 and "algos[1]: 'oracle' unknown" in res.stderr
    out = tmp_path / "keep"
    out.mkdir()
    (out / "metrics.json").write_text("precious")
    res = arl("evaluate", "env=site_small", "eval.episodes=1", f"output={out}")
    assert res.returncode == 2 and "overwrite=true" in res.stderr
    assert (out / "metrics.json").read_text() == "precious"
    res = arl("evaluate", "env=site_small", "eval.episodes=1", f"output={out}", "overwrite=true")
    assert res.returncode == 0 and (out / "metrics.json").read_text() != "precious"


def test_usage_without_command():
    res = arl()
    assert res.returncode == 2 and "usage: arl" in res.stderr
