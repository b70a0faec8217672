"""``arl tune``: the search space, a study run from the command line, continuing it, two worker
processes on one study, and the pruner's path."""

import csv
import subprocess
import sys

import optuna
import pytest
import yaml

from arl.cli import UsageError, _compose, main, validate_command_line
from arl.envs.config import ConfigError
from arl.registry import algorithm_config
from arl.tune import load_tune, open_study, reporter, tune_from_dict

ARGS = ["algo=iql", "env=site_small", "train.iterations=4", "train.eval_every=2", "train.eval_episodes=1", "train.n_envs=2",
        "train.steps_per_env=8", "train.progress=false", "logger.wandb.mode=disabled"]


def test_bad_search_spaces_name_the_field():
    fields = {"lr", "gamma", "num_cells"}
    with pytest.raises(ConfigError, match=r"tune x: space.nope: not a field of the learner \(allowed: gamma, lr, num_cells\)"):
        tune_from_dict({"space": {"nope": {"low": 0, "high": 1}}}, "x", fields)
    with pytest.raises(ConfigError, match="tune x: space.lr: needs low < high"):
        tune_from_dict({"space": {"lr": {"low": 0.0, "high": 0.1, "log": True}}}, "x", fields)
    with pytest.raises(ConfigError, match="tune x: space.gamma: give 'low' and 'high'"):
        tune_from_dict({"space": {"gamma": {"low": 0.9}}}, "x", fields)
    with pytest.raises(ConfigError, match="tune x: trials: must be a positive integer"):
        tune_from_dict({"trials": 0, "space": {"lr": {"choices": [0.1]}}}, "x", fields)
    with pytest.raises(ConfigError, match="tune: 'nope' unknown"):
        load_tune("nope", fields)
    with pytest.raises(UsageError, match=r"tune smoke: space.lr: must be in \[1e-07, 1.0\], got 2.0"):
        validate_command_line("tune", ["tune=smoke", "tune.space.lr.high=2.0", *ARGS], False)
    with pytest.raises(UsageError, match="tune: give a search space"):
        validate_command_line("tune", ARGS, False)
    with pytest.raises(UsageError, match="algo: 'ptq' does not learn"):
        validate_command_line("tune", ["tune=smoke", "algo=ptq"], False)


def test_a_study_from_the_command_line_writes_trials_and_the_tuned_config_and_continues(tmp_path):
    out = tmp_path / "tune"
    assert main(["tune", "tune=smoke", *ARGS, f"output={out}"]) == 0
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert len(rows) == 2 and {r["state"] for r in rows} <= {"complete", "pruned"} and rows[0]["state"] == "complete"
    assert all(1e-4 <= float(r["lr"]) <= 1e-2 and r["num_cells"] in ("16", "32") for r in rows)
    text = (out / "iql_tuned.yaml").read_text()
    params = yaml.safe_load(text)
    assert text.startswith("# @package algo\n") and set(params) == {"lr", "num_cells"}
    assert algorithm_config("iql", params).lr == params["lr"]
    (tmp_path / "search" / "tuned").mkdir(parents=True)  # as if copied to configs/tuned/mine.yaml
    (tmp_path / "search" / "tuned" / "mine.yaml").write_text(text)
    composed = _compose(["algo=iql", "tuned=mine", f"hydra.searchpath=[file://{tmp_path / 'search'}]"]).algo
    assert composed.name == "iql" and composed.lr == params["lr"] and composed.num_cells == params["num_cells"]
    assert (out / "study.db").exists() and (out / "trials" / "0" / "checkpoints" / "best.pt").exists()
    assert not list(out.glob("trials/*/checkpoints/last.pt"))  # trials are never resumed
    assert main(["tune", "tune=smoke", "tune.trials=3", *ARGS, f"output={out}"]) == 0  # the same study, one more trial
    assert len(list(csv.DictReader(open(out / "trials.csv")))) == 3


def test_two_worker_processes_share_one_study_through_the_journal(tmp_path):
    out = tmp_path / "tune"
    cmd = [sys.executable, "-m", "arl", "tune", "tune=smoke", "tune.trials=3", "tune.storage=journal", *ARGS, f"output={out}"]
    workers = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for w in workers:
        _, err = w.communicate(timeout=600)
        assert w.returncode == 0, err
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(out / "journal.log")))
    trials = optuna.load_study(study_name="smoke-iql-site_small", storage=storage).get_trials()
    finished = [t for t in trials if t.state in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)]
    assert len(finished) >= 3 and len({t.number for t in trials}) == len(trials)


def test_the_pruner_stops_a_trial_at_an_evaluation(tmp_path):
    class Trial:
        def __init__(self):
            self.reported = []

        def report(self, value, step):
            self.reported.append((step, value))

        def should_prune(self):
            return len(self.reported) >= 2

    class State:
        last_eval = 1.5

    trial = Trial()
    report = reporter(trial)
    report(State())
    with pytest.raises(optuna.TrialPruned, match="pruned after evaluation 2"):
        report(State())
    assert trial.reported == [(0, 1.5), (1, 1.5)]
    spec = tune_from_dict({"space": {"lr": {"choices": [0.1]}}, "prune": False}, "x", {"lr"})
    assert isinstance(open_study(spec, tmp_path, "s").pruner, optuna.pruners.NopPruner)


def test_the_shipped_tuned_parameters_lay_over_the_algo():
    from arl.configs import CONFIG_ROOT

    tuned = yaml.safe_load((CONFIG_ROOT / "tuned" / "iql_sparse_depots.yaml").read_text())
    composed = _compose(["algo=iql", "tuned=iql_sparse_depots"]).algo
    assert composed.name == "iql" and {k: composed[k] for k in tuned} == tuned
    params = {k: v for k, v in composed.items() if k != "name"}
    assert algorithm_config("iql", params).eps_frames == tuned["eps_frames"]
