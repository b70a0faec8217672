"""Fault sweeps (``arl benchmark sweep=NAME``): loading, levels, outputs, and the curves' data."""

import csv
import json

import pytest

from arl.cli import UsageError, main, validate_command_line
from arl.envs.config import ConfigError, load_scenario
from arl.sweep import load_sweep, sweep_from_dict


def test_bad_sweeps_name_the_field(tmp_path):
    with pytest.raises(ConfigError, match=r"sweep x: axes.a.field: 'nope' unknown \(allowed: downtime_fraction"):
        sweep_from_dict({"axes": {"a": {"field": "nope", "values": [0]}}}, "x")
    with pytest.raises(ConfigError, match="sweep x: axes.a.values: give a non-empty list"):
        sweep_from_dict({"axes": {"a": {"field": "comm_dropout", "values": []}}}, "x")
    with pytest.raises(ConfigError, match="sweep x: axes.a: must be a mapping with 'field' and 'values'"):
        sweep_from_dict({"axes": {"a": [0.1]}}, "x")
    with pytest.raises(ConfigError, match="sweep x: must hold a mapping with a non-empty 'axes'"):
        sweep_from_dict({"axes": {}}, "x")
    with pytest.raises(ConfigError, match="sweep: 'nope' unknown"):
        load_sweep("nope")
    bad = sweep_from_dict({"axes": {"down": {"field": "downtime_fraction", "values": [0.5, 1.0]}}}, "x")
    with pytest.raises(ConfigError, match=r"sweep x: axes.down: value 1.0: .*downtime_fraction"):
        bad.levels(load_scenario("site_small"))
    with pytest.raises(UsageError, match="sweep: a sweep runs on one scenario"):
        validate_command_line("benchmark", ["sweep=smoke", "suite=smoke"], False)
    with pytest.raises(UsageError, match="sweep: only arl benchmark runs a sweep"):
        validate_command_line("evaluate", ["sweep=smoke"], False)


def test_each_axis_varies_its_field_alone_from_the_scenarios_own_faults():
    site = load_scenario("site_small", faults={"sensor_noise": 0.1})
    levels = load_sweep("robustness").levels(site)
    assert [(a.name, v) for a, v, _ in levels][:5] == [("downtime", v) for v in (0.0, 0.1, 0.2, 0.3, 0.4)]
    for axis, value, scenario in levels:
        for name, own in vars(site.faults).items():
            assert getattr(scenario.faults, name) == (value if name == axis.field else own)


def test_sweep_writes_curves_of_every_method_on_the_same_episodes(tmp_path):
    out = tmp_path / "sweep"
    assert main(["benchmark", "sweep=smoke", "env=site_small", "algos=[greedy,ptq]", "eval.episodes=2",
                 "eval.progress=false", f"output={out}"]) == 0
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert [(r["axis"], float(r["level"]), r["method"]) for r in rows] == [
        (axis, level, m) for axis in ("downtime", "comm_dropout") for level in (0.0, 0.2 if axis == "downtime" else 0.5)
        for m in ("greedy", "ptq")]
    assert (out / "downtime.png").stat().st_size > 0 and (out / "comm_dropout.png").exists() and (out / "sweep.md").exists()
    def at(folder, root=out):  # every figure but the wall time per decision
        methods = json.loads((root / folder / "metrics.json").read_text())["methods"]
        return [{k: v for k, v in m.items() if "decision_ms" not in k} for m in methods]

    assert at("downtime/0") == at("comm_dropout/0")  # the scenario as it is, played once
    plain = tmp_path / "plain"  # level 0 is the plain benchmark of the scenario, on the same seeds
    assert main(["benchmark", "env=site_small", "algos=[greedy,ptq]", "eval.episodes=2", "eval.progress=false",
                 f"output={plain}"]) == 0
    assert at(".", plain) == at("downtime/0")
    down = {r["method"]: r for r in rows if r["axis"] == "downtime" and float(r["level"]) == 0.2}
    assert all(float(r["task_success"]) <= 100 for r in down.values())


def test_two_sweeps_of_differently_trained_agents_compare_against_the_best_classical_method(tmp_path):
    from arl.sweep import compare_sweeps

    head = "axis,field,level,method,episodes,sr,sr_ci95,task_success,task_success_ci95,tct_censored,tct_censored_ci95,ec,ec_ci95\n"
    row = lambda level, method, tct, sr=100: f"downtime,downtime_fraction,{level},{method},20,{sr},0,100,0,{tct},1.5,40,1\n"  # noqa: E731
    for name, mine in (("plain", (200, 300)), ("faults", (210, 280))):
        (tmp_path / name).mkdir()
        (tmp_path / name / "sweep.csv").write_text(
            head + row(0.0, "ptq", 220) + row(0.0, "greedy", 205) + row(0.0, "iql", mine[0])
            + row(0.2, "ptq", 320, 90) + row(0.2, "greedy", 310, 95) + row(0.2, "iql", mine[1], 85))
    text = compare_sweeps({"plain": tmp_path / "plain", "faults": tmp_path / "faults"}, "iql")
    lines = text.splitlines()
    assert "| iql (plain) | iql (faults) |" in lines[2]
    assert lines[4] == "| downtime | 0 | greedy 205.0 ± 1.5 (100) | 200.0 ± 1.5 (100) | 210.0 ± 1.5 (100) |"
    assert lines[5] == "| downtime | 0.2 | greedy 310.0 ± 1.5 (95) | 300.0 ± 1.5 (85) | 280.0 ± 1.5 (85) |"
    with pytest.raises(ValueError, match="no vdn at downtime = 0"):
        compare_sweeps({"plain": tmp_path / "plain"}, "vdn")
