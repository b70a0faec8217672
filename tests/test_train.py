import json
import os
import shlex
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from arl.algos.iql import IQLConfig
from arl.cli import UsageError, validate_command_line
from arl.envs.config import ConfigError, load_scenario
from arl.registry import ALGORITHMS, algorithm_config, make_policy
from arl.train import Interrupted, Trainer, TrainConfig, TrainingError, read_checkpoint

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}


def trainer(run_dir, iterations=4, share=False, checkpoint_every=2, time_budget=0.0, keep_evaluated=False, eval_episodes=1,
            **algo):
    cfg = IQLConfig(share_params=share, eps_frames=500, batch_size=32, updates_per_batch=2, num_cells=32, **algo)
    train = TrainConfig(n_envs=2, steps_per_env=8, iterations=iterations, eval_every=2, eval_episodes=eval_episodes,
                        checkpoint_every=checkpoint_every, time_budget=time_budget, keep_evaluated=keep_evaluated,
                        progress=False)
    return Trainer(load_scenario("site_small"), "iql_shared" if share else "iql", cfg, PAPER, train, run_dir, loggers=[])


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """A 4-iteration run without stops: what every stopped and resumed run must end equal to."""
    full = trainer(tmp_path_factory.mktemp("full"))
    full.train()
    return full


def resume_to_the_end(run_dir):
    resumed = trainer(run_dir)
    resumed.load(run_dir / "checkpoints" / "last.pt")
    resumed.train()
    return resumed


def assert_same_final_state(a, b, same_evaluations=True):
    for k, v in a.algo.loss.state_dict().items():
        assert torch.equal(v, b.algo.loss.state_dict()[k]), k
    names = ("iteration", "frames", "updates", "episodes") + (("best_score", "last_eval") if same_evaluations else ())
    for name in names:
        assert getattr(a.state, name) == getattr(b.state, name), name


def checkpoint_iteration(run_dir):
    return read_checkpoint(run_dir / "checkpoints" / "last.pt")["state"]["iteration"]


def signal_on_call(obj, name, call, *signums, wrap=False):
    """Make the ``call``-th call of ``obj.name`` send ``signums`` to this process first (``wrap``:
    turn the KeyboardInterrupt of an immediate stop into another error, as some libraries do)."""
    real, calls = getattr(obj, name), {"n": 0}

    def patched(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == call:
            try:
                for signum in signums:
                    os.kill(os.getpid(), signum)
            except KeyboardInterrupt as exc:
                if wrap:
                    raise RuntimeError("a library wrapped it") from exc
                raise
        return real(*args, **kwargs)

    setattr(obj, name, patched)


LEARNERS = sorted(name for name, spec in ALGORITHMS.items() if spec.learns)


@pytest.mark.parametrize("name", LEARNERS)
def test_smoke_training_of_every_learner_from_config(tmp_path, name):
    params = {"eps_frames": 500, "batch_size": 32, "updates_per_batch": 2, "num_cells": 32}
    train = TrainConfig(n_envs=2, steps_per_env=8, iterations=4, eval_every=2, eval_episodes=1, checkpoint_every=2, progress=False)
    t = Trainer(load_scenario("site_small"), name, algorithm_config(name, params), PAPER, train, tmp_path, loggers=[])
    state = t.train()
    assert state.iteration == 4 and state.frames == 4 * 16 and state.updates == 8
    assert (tmp_path / "checkpoints" / "last.pt").is_file() and (tmp_path / "checkpoints" / "best.pt").is_file()
    assert ALGORITHMS[name].needs_state == t.algo.needs_state
    policy = make_policy(name, params, tmp_path / "checkpoints" / "best.pt", load_scenario("site_small"))
    assert policy.learns


def test_keep_evaluated_keeps_every_evaluated_policy_and_changes_nothing_else(tmp_path, uninterrupted):
    kept = trainer(tmp_path, keep_evaluated=True)
    kept.train()
    assert_same_final_state(uninterrupted, kept)
    files = sorted((tmp_path / "checkpoints").glob("eval_*.pt"))
    assert [f.name for f in files] == ["eval_000000032.pt", "eval_000000064.pt"]  # evaluations at iterations 2 and 4
    blobs = [read_checkpoint(f) for f in files]
    assert [b["state"]["frames"] for b in blobs] == [32, 64]
    best = read_checkpoint(tmp_path / "checkpoints" / "best.pt")
    chosen = min(blobs, key=lambda b: b["state"]["last_eval"])
    assert chosen["state"]["last_eval"] == best["state"]["best_score"]
    for key, value in best["policy"].items():
        assert torch.equal(value, chosen["policy"][key]), key
    assert make_policy("iql", {}, files[0], load_scenario("site_small")).learns


def test_the_evaluations_do_not_change_the_training(tmp_path, uninterrupted):
    """How a run is validated (here 3 episodes instead of 1) changes what it selects, never what it
    learns: an evaluation leaves every random stream the training draws from as it found it."""
    import random

    longer = trainer(tmp_path, eval_episodes=3)
    evaluate, calls = longer.evaluate, []

    def streams():
        _, keys, *position = np.random.get_state()
        return torch.get_rng_state(), keys, position, random.getstate()

    def untouched(*args, **kwargs):
        before = streams()
        out = evaluate(*args, **kwargs)
        after = streams()
        assert torch.equal(before[0], after[0]) and np.array_equal(before[1], after[1]) and before[2:] == after[2:]
        calls.append(out)
        return out

    longer.evaluate = untouched
    longer.train()
    assert len(calls) == 2
    assert_same_final_state(uninterrupted, longer, same_evaluations=False)


def test_checkpoint_round_trip(tmp_path):
    a = trainer(tmp_path)
    a.train()
    rng_at_save = torch.get_rng_state()
    b = trainer(tmp_path / "other")
    b.load(tmp_path / "checkpoints" / "last.pt")
    for (k, va), vb in zip(a.algo.loss.state_dict().items(), b.algo.loss.state_dict().values()):
        assert torch.equal(va, vb), k
    sa, sb = a.algo.optimizer.state_dict()["state"], b.algo.optimizer.state_dict()["state"]
    assert sa.keys() == sb.keys() and all(torch.equal(sa[i]["exp_avg_sq"], sb[i]["exp_avg_sq"]) for i in sa)
    assert len(a.algo.buffer) == len(b.algo.buffer) == 64
    assert torch.equal(a.algo.buffer[:][("next", "agents", "reward")], b.algo.buffer[:][("next", "agents", "reward")])
    assert torch.equal(b._resume["rng"]["torch"], rng_at_save)
    assert np.array_equal(b._resume["episodes"], a.env.base_env._episodes)
    assert b.state == a.state and float(b.algo.exploration.eps) == float(a.algo.exploration.eps)


def test_interrupted_then_resumed_equals_uninterrupted(tmp_path, uninterrupted):
    trainer(tmp_path, iterations=3).train()  # its end evaluates at iteration 3, which the full run does not
    assert_same_final_state(uninterrupted, resume_to_the_end(tmp_path), same_evaluations=False)


# Where a stop request lands: (the object, its method, which call), and the boundary the run stops
# at. Collection steps the 2 sites 8 times per iteration; evaluation runs at iterations 2 and 4.
DURING = {
    "collection": (lambda t: t.env.base_env, "_step", 20, 3),
    "update": (lambda t: t, "_update", 3, 3),
    "evaluation": (lambda t: t, "evaluate", 1, 2),
}


@pytest.mark.parametrize("during,signum", [(d, signal.SIGINT) for d in DURING] + [("collection", signal.SIGTERM)],
                         ids=lambda v: signal.Signals(v).name if isinstance(v, signal.Signals) else v)
def test_a_signal_stops_at_the_next_boundary_and_resumes_exactly(tmp_path, uninterrupted, during, signum):
    t = trainer(tmp_path, checkpoint_every=100)  # only the stop writes last.pt
    owner, name, call, boundary = DURING[during]
    signal_on_call(owner(t), name, call, signum)
    before = signal.getsignal(signum)
    with pytest.raises(Interrupted) as stop:
        t.train()
    assert (stop.value.signum, stop.value.saved, stop.value.iteration) == (signum, True, boundary)
    assert stop.value.exit_code == {signal.SIGINT: 130, signal.SIGTERM: 143}[signum]
    assert signal.getsignal(signum) is before
    assert checkpoint_iteration(tmp_path) == boundary
    assert_same_final_state(uninterrupted, resume_to_the_end(tmp_path))


@pytest.mark.parametrize("second", ["in_the_same_update", "while_the_stop_is_written"])
def test_a_second_sigint_stops_at_once_and_keeps_the_last_checkpoint(tmp_path, uninterrupted, monkeypatch, second):
    t = trainer(tmp_path)  # last.pt at iteration 2; the first SIGINT lands in iteration 3's update
    if second == "in_the_same_update":
        signal_on_call(t, "_update", 3, signal.SIGINT, signal.SIGINT, wrap=True)
    else:
        signal_on_call(t, "_update", 3, signal.SIGINT)
        real_save = torch.save

        def half_written(blob, path):
            if blob["state"]["iteration"] == 3:
                path.write_bytes(b"half a checkpoint")
                os.kill(os.getpid(), signal.SIGINT)
            real_save(blob, path)

        monkeypatch.setattr(torch, "save", half_written)
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(Interrupted) as stop:
        t.train()
    assert (stop.value.saved, stop.value.iteration, stop.value.exit_code) == (False, 2, 130)
    assert signal.getsignal(signal.SIGINT) is before
    monkeypatch.undo()
    assert checkpoint_iteration(tmp_path) == 2
    assert_same_final_state(uninterrupted, resume_to_the_end(tmp_path))


def test_time_budget_ends_the_run_at_a_boundary(tmp_path, uninterrupted):
    state = trainer(tmp_path, checkpoint_every=100, time_budget=1e-6).train()
    assert state.iteration == 1 and checkpoint_iteration(tmp_path) == 1
    assert_same_final_state(uninterrupted, resume_to_the_end(tmp_path))


def test_non_finite_loss_is_reported(tmp_path):
    t = trainer(tmp_path)
    with torch.no_grad():
        next(t.algo.qnet.parameters()).fill_(float("nan"))
    with pytest.raises(TrainingError, match=r"non-finite loss .* at update 0 \(key 'loss'\)"):
        t.train()


def test_missing_and_mismatched_checkpoints(tmp_path):
    t = trainer(tmp_path)
    with pytest.raises(ConfigError, match="checkpoint: .*nope.pt not found"):
        t.load(tmp_path / "nope.pt")
    (tmp_path / "junk.pt").write_text("not a checkpoint")
    with pytest.raises(ConfigError, match="not a readable checkpoint"):
        t.load(tmp_path / "junk.pt")
    t.train()
    other = Trainer(load_scenario("site_small"), "iql", IQLConfig(num_cells=64), PAPER,
                    TrainConfig(n_envs=2, steps_per_env=8, iterations=1, progress=False), tmp_path / "o", loggers=[])
    with pytest.raises(TrainingError, match="its algo_cfg differs"):
        other.load(tmp_path / "checkpoints" / "last.pt")


def arl(*args):
    return subprocess.run([sys.executable, "-m", "arl", *args], capture_output=True, text=True, timeout=600)


CLI_TINY = ["algo=iql", "env=site_small", "train.n_envs=2", "train.steps_per_env=8", "train.eval_every=2",
            "train.eval_episodes=1", "train.progress=false", "logger.wandb.mode=disabled", "algo.batch_size=16"]


def test_cli_train_resume_and_evaluate_from_checkpoint(tmp_path):
    run = tmp_path / "run"
    res = arl("train", *CLI_TINY, "train.iterations=2", f"output={run}")
    assert res.returncode == 0, res.stderr
    assert (run / "logs" / "scalars" / "train" / "loss.csv").is_file() and (run / "config.yaml").is_file()
    assert (run / "logs" / "scalars" / "reward" / "collaboration.csv").is_file()
    for name in ("task_success", "tct_censored_normalized"):  # issue 10's metrics, logged at every evaluation
        assert (run / "logs" / "scalars" / "eval" / f"{name}.csv").is_file()
    assert (run / "curves.png").stat().st_size > 0
    res = arl("train", *CLI_TINY, "train.iterations=4", f"resume={run}")
    assert res.returncode == 0, res.stderr
    assert "4 iterations" in res.stdout
    out = tmp_path / "eval"
    res = arl("evaluate", "algo=iql", "env=site_small", f"checkpoint={run / 'checkpoints' / 'last.pt'}", "eval.episodes=2", f"output={out}")
    assert res.returncode == 0, res.stderr
    assert json.loads((out / "metrics.json").read_text())["methods"][0]["method"] == "iql"
    res = arl("train", *CLI_TINY, f"output={run}")
    assert res.returncode == 2 and "resume=" in res.stderr


def test_state_ablation_trains_with_the_smaller_observation(tmp_path):
    site = load_scenario("site_small", obs={"use_global": False, "broadcast_period": 20.0})
    train = TrainConfig(n_envs=2, steps_per_env=8, iterations=2, eval_every=2, eval_episodes=1, progress=False)
    t = Trainer(site, "iql", algorithm_config("iql", {"batch_size": 16}), PAPER, train, tmp_path, loggers=[])
    full = Trainer(load_scenario("site_small"), "iql", algorithm_config("iql", {"batch_size": 16}), PAPER, train, tmp_path / "f", loggers=[])
    assert t.meta()["n_obs"] == full.meta()["n_obs"] - full.env.base_env.core.obs.global_size
    assert t.train().iteration == 2


@pytest.mark.parametrize("signum,resume", [(signal.SIGINT, True), (signal.SIGTERM, False)], ids=["SIGINT", "SIGTERM"])
def test_cli_stops_on_a_signal_with_a_checkpoint_and_the_command_that_resumes(tmp_path, signum, resume):
    run = tmp_path / "run"
    last = run / "checkpoints" / "last.pt"
    proc = subprocess.Popen([sys.executable, "-m", "arl", "train", *CLI_TINY, "train.iterations=100000", "train.eval_every=100000",
                             "train.checkpoint_every=1", f"output={run}"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not last.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143}[signum], err
    assert "Traceback" not in err
    stopped = read_checkpoint(last)["state"]["iteration"]
    assert f"stopped by {signal.Signals(signum).name} at iteration {stopped}: checkpoint saved to {last}" in out
    command = shlex.split(next(line for line in out.splitlines() if line.startswith("continue with: "))[len("continue with: "):])
    assert command[:2] == ["arl", "train"] and f"resume={run}" in command
    if resume:  # the printed command continues the run; a time budget ends it cleanly one iteration later
        res = arl("train", *command[2:], "train.time_budget=0.001")
        assert res.returncode == 0, res.stderr
        assert f"time budget of 0.001 s spent at iteration {stopped + 1} of 100000; continue with: arl train" in res.stdout
        assert read_checkpoint(last)["state"]["iteration"] == stopped + 1


def test_time_budget_is_a_number_of_seconds(tmp_path):
    with pytest.raises((ConfigError, UsageError), match=r"^train.time_budget: must be in \[0.0, inf\], got -1$"):
        validate_command_line("train", [*CLI_TINY, "train.time_budget=-1", f"output={tmp_path}"], multirun=False)


def test_resume_refuses_a_policy_only_or_old_layout_checkpoint(tmp_path):
    t = trainer(tmp_path, iterations=2)
    t.train()
    with pytest.raises(TrainingError, match="holds only the policy; resume from checkpoints/last.pt"):
        trainer(tmp_path / "b").load(tmp_path / "checkpoints" / "best.pt")
    blob = torch.load(tmp_path / "checkpoints" / "last.pt", weights_only=False)
    blob["buffer"] = blob.pop("learner")["buffer"]
    torch.save(blob, tmp_path / "old.pt")
    with pytest.raises(TrainingError, match="older ARL-DTA"):
        trainer(tmp_path / "c").load(tmp_path / "old.pt")
