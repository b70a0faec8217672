"""Bayesian hyperparameter tuning of a learner (``arl tune``; the paper's method, issue 11 §5).

Optuna's TPE sampler proposes the learner's parameters from a search space declared in
``configs/tune/NAME.yaml``; each trial is a short ``arl train`` run (the command line's ``train.*``
budget) scored by its best evaluation on the run's evaluation seeds (``train.eval_seed``: selection
seeds, never a reported result's), and a median pruner stops a trial whose intermediate evaluation
is worse than the median of earlier trials at the same point. The study lives in
``OUTPUT/study.db`` (SQLite) unless ``tune.storage`` says otherwise: ``journal`` (a journal file,
``OUTPUT/journal.log``: Optuna's choice for several worker processes on one machine) or an RDB URL
(``postgresql://...``, ``mysql://...``) that workers on many machines share. Running the same
command again, or in several processes at once, continues the same study.

Outputs: ``OUTPUT/trials/<number>/`` (each trial's run folder), ``OUTPUT/trials.csv`` (every trial's
state, score and parameters), and ``OUTPUT/<algo>_tuned.yaml``, the best parameters as a
``configs/tuned/`` file: ``arl train algo=iql tuned=NAME`` lays them over the algorithm's fields.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import yaml

from .configs import config_file, shipped
from .envs.config import ConfigError

@dataclass(frozen=True)
class Dimension:
    """One parameter of the search space: a float or int range (``low``, ``high``, ``log``) or a
    list of ``choices``."""

    name: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple[Any, ...] = ()

    def suggest(self, trial: Any) -> Any:
        if self.choices:
            return trial.suggest_categorical(self.name, list(self.choices))
        if self.integer:
            return trial.suggest_int(self.name, int(self.low), int(self.high), log=self.log)
        return trial.suggest_float(self.name, float(self.low), float(self.high), log=self.log)


@dataclass(frozen=True)
class TuneSpec:
    name: str
    trials: int
    storage: str | None  # None: SQLite in the output folder; "journal"; or an RDB URL
    seed: int  # the TPE sampler's
    startup_trials: int  # random trials before TPE models the results
    prune: bool
    warmup_evaluations: int  # evaluations of a trial before the pruner may stop it
    space: tuple[Dimension, ...]



def _dimension(name: str, entry: Any, where: str) -> Dimension:
    if not isinstance(entry, Mapping):
        raise ConfigError(f"{where}: must be a mapping with 'low' and 'high', or 'choices'")
    if "choices" in entry:
        if set(entry) != {"choices"} or not isinstance(entry["choices"], list) or not entry["choices"]:
            raise ConfigError(f"{where}: 'choices' must be a non-empty list and stand alone")
        return Dimension(name, choices=tuple(entry["choices"]))
    if not {"low", "high"} <= set(entry) or set(entry) - {"low", "high", "log", "int"}:
        raise ConfigError(f"{where}: give 'low' and 'high' (and optionally 'log', 'int'), or 'choices'")
    low, high = float(entry["low"]), float(entry["high"])
    if not low < high or (entry.get("log") and low <= 0):
        raise ConfigError(f"{where}: needs low < high (and low > 0 with log), got {low} and {high}")
    return Dimension(name, low, high, bool(entry.get("log", False)), bool(entry.get("int", False)))


def tune_from_dict(data: Any, label: str, fields: set[str]) -> TuneSpec:
    """Validate a tuning YAML's mapping; ``fields`` are the learner's config fields (the names the
    space may use)."""
    where = f"tune {label}"
    if not isinstance(data, Mapping) or not isinstance(data.get("space"), Mapping) or not data["space"]:
        raise ConfigError(f"{where}: must hold a mapping with a non-empty 'space' mapping")
    space = []
    for name, entry in data["space"].items():
        if name not in fields:
            raise ConfigError(f"{where}: space.{name}: not a field of the learner (allowed: {', '.join(sorted(fields))})")
        space.append(_dimension(str(name), entry, f"{where}: space.{name}"))
    trials = data.get("trials", 20)
    if not isinstance(trials, int) or trials < 1:
        raise ConfigError(f"{where}: trials: must be a positive integer, got {trials!r}")
    return TuneSpec(str(data.get("name", label)), trials, data.get("storage"), int(data.get("seed", 0)),
                    int(data.get("startup_trials", 5)), bool(data.get("prune", True)), int(data.get("warmup_evaluations", 1)),
                    tuple(space))


def load_tune(spec: str | Path | Mapping[str, Any], fields: set[str]) -> TuneSpec:
    """A shipped tuning spec (``configs/tune/NAME.yaml``), a YAML path, or the mapping Hydra composed."""
    if isinstance(spec, Mapping):
        return tune_from_dict(spec, str(spec.get("name", "?")), fields)
    path = config_file(spec, "tune")
    if not path.exists():
        raise ConfigError(f"tune: {str(spec)!r} unknown (allowed: {', '.join(shipped('tune'))}, or a .yaml path)")
    return tune_from_dict(yaml.safe_load(path.read_text()), path.stem, fields)


def open_study(spec: TuneSpec, output: Path, study_name: str):
    """The study (created, or loaded to continue) with the TPE sampler and the median pruner."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    output.mkdir(parents=True, exist_ok=True)
    if spec.storage == "journal":
        storage: Any = JournalStorage(JournalFileBackend(str(output / "journal.log")))
    else:  # an RDB URL as given, by default SQLite in the output folder
        storage = spec.storage or f"sqlite:///{(output / 'study.db').resolve()}"
    pruner = (optuna.pruners.MedianPruner(n_startup_trials=spec.startup_trials, n_warmup_steps=spec.warmup_evaluations - 1)
              if spec.prune else optuna.pruners.NopPruner())
    sampler = optuna.samplers.TPESampler(seed=spec.seed, n_startup_trials=spec.startup_trials)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.create_study(study_name=study_name, storage=storage, sampler=sampler, pruner=pruner,
                               direction="minimize", load_if_exists=True)


def reporter(trial: Any) -> Any:
    """A trainer's ``on_evaluation`` that reports each evaluation's score to ``trial`` and raises
    ``optuna.TrialPruned`` when the pruner says so."""
    import optuna

    count = [0]

    def report(state: Any) -> None:
        trial.report(state.last_eval, count[0])
        count[0] += 1
        if trial.should_prune():
            raise optuna.TrialPruned(f"pruned after evaluation {count[0]} (score {state.last_eval:.4g})")

    return report


def write_summary(study: Any, output: Path, algo: str, defaults: Mapping[str, Any]) -> dict[str, Any] | None:
    """``trials.csv`` and, once a trial completed, ``<algo>_tuned.yaml``; return the best parameters."""
    trials = study.get_trials(deepcopy=False)
    names = sorted({k for t in trials for k in t.params})
    with open(output / "trials.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["number", "state", "score", "evaluations", *names])  # a pruned trial's score: its last evaluation
        for t in trials:
            score = t.value if t.value is not None else math.nan
            writer.writerow([t.number, t.state.name.lower(), score, len(t.intermediate_values), *(t.params.get(n, "") for n in names)])
    complete = [t for t in trials if t.state.name == "COMPLETE"]
    if not complete:
        return None
    best = min(complete, key=lambda t: t.value)
    head = (f"# @package algo\n# The parameters of {algo} tuned by `arl tune` ({len(complete)} completed trials of "
            f"{len(trials)}; best: trial {best.number}, selection score {best.value:.4g}).\n# Copy to "
            f"configs/tuned/NAME.yaml and use with: algo={algo} tuned=NAME (laid over the algo's own fields).\n")
    body = {k: v for k, v in best.params.items() if k in defaults}
    (output / f"{algo}_tuned.yaml").write_text(head + yaml.safe_dump(body, sort_keys=False))
    return dict(best.params)


def run_study(spec: TuneSpec, site: Any, algo: str, base_params: Mapping[str, Any], reward_terms: Mapping[str, Any],
              train_cfg: Any, output: Path) -> tuple[Any, dict[str, Any] | None]:
    """Run trials until the study holds ``spec.trials`` finished (complete or pruned) ones, counting
    those of every worker on the same storage; return the study and the best parameters."""
    from optuna.study import MaxTrialsCallback
    from optuna.trial import TrialState
    from torchrl.record.loggers import CSVLogger

    from .registry import algorithm_config
    from .train import Trainer, last_checkpoint

    study = open_study(spec, output, f"{spec.name}-{algo}-{site.name}")

    def objective(trial: Any) -> float:
        params = {**base_params, **{d.name: d.suggest(trial) for d in spec.space}}
        run = output / "trials" / str(trial.number)
        trainer = Trainer(site, algo, algorithm_config(algo, params), reward_terms, train_cfg, run,
                          loggers=[CSVLogger(exp_name="logs", log_dir=str(run))])
        trainer.on_evaluation = reporter(trial)
        try:
            return float(trainer.train().best_score)
        finally:  # a trial is never resumed: its last.pt (replay buffer included, ~0.5 GB) would only fill the disk
            last_checkpoint(run).unlink(missing_ok=True)

    done = (TrialState.COMPLETE, TrialState.PRUNED)
    left = spec.trials - len(study.get_trials(deepcopy=False, states=done))
    if left > 0:
        study.optimize(objective, n_trials=left, callbacks=[MaxTrialsCallback(spec.trials, states=done)])
    return study, write_summary(study, output, algo, base_params)
