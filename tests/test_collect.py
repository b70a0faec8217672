"""Sweeps that scale out: Hydra's joblib launcher runs multirun jobs in parallel, the SLURM
launcher preset composes, and ``arl collect`` gathers many jobs' results into one table."""

import json
import subprocess
import sys

import pytest
import yaml
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

import arl.cli  # noqa: F401  (registers the env and failures schemas the configs build on)
from arl.collect import collect, collect_rows
from arl.configs import CONFIG_ROOT


def arl(*args, cwd):
    return subprocess.run([sys.executable, "-m", "arl", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def write_job(folder, failures, seed, methods):
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(yaml.safe_dump({"failures": {"name": failures}, "eval": {"seed": seed}, "checkpoint": None}))
    summaries = [{"method": m, "episodes": 5, "tct_censored_mean": t, "tct_censored_normalized_mean": t / 100, "ec_mean": 1000.0 * t,
                  "sr": 100.0, "task_success_mean": 0.5} for m, t in methods.items()]
    (folder / "metrics.json").write_text(json.dumps({"scenario": "box", "methods": summaries}))


def test_collect_groups_jobs_and_gives_the_mean_over_them(tmp_path):
    write_job(tmp_path / "0", "none", 0, {"ptq": 200.0, "greedy": 190.0})
    write_job(tmp_path / "1", "none", 1, {"ptq": 210.0, "greedy": 192.0})
    write_job(tmp_path / "2" / "downtime" / "0.2", "none", 0, {"ptq": 300.0})
    rows = collect_rows(tmp_path)
    assert len(rows) == 5 and {r["variant"] for r in rows} == {"", "downtime/0.2"}
    assert {(r["folder"], r["eval_seed"]) for r in rows} == {("0", 0), ("1", 1), ("2/downtime/0.2", 0)}
    table = collect(tmp_path)
    ptq = next(line for line in table.splitlines() if line.startswith("| . | box | none | ptq |"))
    assert "| 2 | 10 | 205.0 ± 63.5 |" in ptq  # mean of 200 and 210, 95% t half-width 12.706 * 5
    assert "| 50.0 ± 0.0 |" in ptq  # task success in %
    assert "| downtime/0.2 | box | none | ptq | 1 | 5 | 300.0 ± 0.0 |" in table
    assert (tmp_path / "collected.csv").exists() and (tmp_path / "collected.md").read_text().strip() == table
    with pytest.raises(FileNotFoundError, match="collect: no metrics.json under"):
        collect(tmp_path / "0" / "nothing")


def test_joblib_multirun_in_parallel_then_collect(tmp_path):
    out = tmp_path / "runs"
    res = arl("evaluate", "-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "algo=ptq", "env=site_small",
              "eval.episodes=1", "eval.progress=false", "eval.seed=0,1", f"output={out}", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "JoblibLauncher" in (out / "multirun.yaml").read_text()
    per_job = [json.loads((out / str(i) / "metrics.json").read_text())["methods"][0]["tct_censored_mean"] for i in (0, 1)]
    res = arl("collect", str(out), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert f"| 2 | 2 | {sum(per_job) / 2:.1f} ±" in res.stdout
    assert arl("collect", cwd=tmp_path).returncode == 2


def test_the_slurm_launcher_preset_composes():
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONFIG_ROOT), version_base=None):
        cfg = compose(config_name="config", overrides=["hydra/launcher=slurm", "hydra.launcher.partition=cpu"],
                      return_hydra_config=True)
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("submitit_launcher.SlurmLauncher")
    assert (launcher.partition, launcher.cpus_per_task, launcher.timeout_min) == ("cpu", 2, 120)
    assert str(launcher.submitit_folder).endswith(".submitit/%j")
