"""The ``arl`` command line (Hydra): ``arl train``, ``arl evaluate``, ``arl benchmark``, ``arl render``,
``arl tune``; and ``arl collect`` (plain arguments).

    arl evaluate algo=ptq env=site10x100 failures=downtime20 eval.episodes=20 eval.seed=0 output=DIR
    arl benchmark env=site10x100 'algos=[ptq,planner,auction,greedy,random]'
    arl benchmark suite=allocation 'algos=[ptq,planner,greedy]'
    arl benchmark sweep=robustness env=site10x100 'algos=[ptq,planner,greedy]'
    arl render algo=planner env=site10x100 output=episode.gif
    arl evaluate -m eval.seed=0,1,2
    arl benchmark -m hydra/launcher=joblib hydra.launcher.n_jobs=2 eval.seed=0,1 output=DIR   # jobs in parallel
    arl collect DIR                                                                         # their results in one table
    arl train algo=iql env=site10x100 reward=hierarchical seed=0 [resume=RUN_DIR]
    arl evaluate algo=iql checkpoint=RUN_DIR/checkpoints/best.pt
    arl tune tune=iql algo=iql env=site10x100 tune.trials=20 train.iterations=200 output=DIR

Every run is validated after composition: a bad name or value stops it with one line naming the
full key and what is allowed, exit status 2, before anything is written. An existing, non-empty
output folder (or an existing GIF) is never written into unless ``overwrite=true``.
"""

from __future__ import annotations

import dataclasses
import itertools
import shlex
import shutil
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException
from torchrl.record.loggers import CSVLogger

from .algos.base import decision_context
from .collect import collect
from .configs import CONFIG_ROOT, config_file, shipped
from .envs.config import ConfigError, FaultConfig, SiteConfig, load_scenario
from .envs.core import EnvCore
from .envs.render import write_episode_gif
from .envs.schema import build, check_value
from .envs.site import Site
from .envs.generators import SPEC_PREFIX
from .envs.structure import StructureError
from .evaluation import EvalConfig, evaluate, read_finished, write_results
from .plots import bar_chart, training_curves
from .provenance import record_machine
from .registry import ALGORITHMS, algorithm_config, make_policy
from .suite import Suite, load_suite, suite_params, team_size_skips, write_suite
from .sweep import Sweep, level_folder, load_sweep, write_sweep
from .tune import TuneSpec, load_tune, run_study
from .train import Interrupted, Trainer, TrainConfig, TrainingError, last_checkpoint, read_checkpoint
from .transforms import reward_transform

COMMANDS = ("train", "evaluate", "benchmark", "render", "tune")
GROUPS = ("env", "algo", "failures", "structure", "reward", "suite", "sweep", "tune")


@dataclass
class FailureScenario(FaultConfig):
    """A ``failures/`` config: a name plus the fault fields."""

    name: str = "none"


def register_schemas() -> None:
    """Register the typed schemas the ``env/`` and ``failures/`` YAMLs build on, so Hydra knows
    every field (any can be overridden on any scenario) and checks its type; and the resolver
    that puts a multirun's record in its output folder, never in the working directory."""
    store = ConfigStore.instance()
    store.store(group="env", name="site_schema", node=SiteConfig)
    store.store(group="failures", name="failures_schema", node=FailureScenario)
    OmegaConf.register_new_resolver("sweep_dir", lambda output: "outputs/multirun" if output is None else output, replace=True)


register_schemas()


class UsageError(Exception):
    """A bad command line or config value; its message is the one line the user sees."""


@dataclass
class Job:
    """A validated run: everything a command needs, checked before anything is written."""

    command: str
    site: SiteConfig
    algos: list[tuple[str, dict[str, Any]]]
    episodes: int
    seed: int
    progress: bool
    output: Path
    overwrite: bool
    config: DictConfig
    checkpoint: Path | None = None
    resume: Path | None = None
    train: TrainConfig | None = None
    reward_terms: dict[str, Any] | None = None
    suite: Suite | None = None
    sweep: Sweep | None = None
    tune: TuneSpec | None = None
    skip: dict[str, str] = field(default_factory=dict)  # suite scenario -> why the learned method cannot play it


def _algo_params(cfg: DictConfig, name: str) -> dict[str, Any]:
    """The fields of algorithm ``name``: the composed ``algo`` section when it is the selected one
    (with its overrides), else its shipped YAML composed with its defaults."""
    if name == cfg.algo.name:
        algo = cfg.algo
    elif GlobalHydra.instance().is_initialized():  # inside a running Hydra app (its own config search path)
        algo = compose(config_name="config", overrides=[f"algo={name}"]).algo
    else:
        algo = _compose([f"algo={name}"]).algo
    params = OmegaConf.to_container(algo, resolve=True)
    params.pop("name")
    return params


def _site_config(cfg: DictConfig) -> SiteConfig:
    env = OmegaConf.to_container(cfg.env, resolve=True)
    faults = OmegaConf.to_container(cfg.failures, resolve=True)
    faults.pop("name", None)
    if cfg.get("structure") is not None:
        env["structure"] = str(cfg.structure.name)
    if cfg.structure_file is not None:
        env["structure"] = str(cfg.structure_file)
    try:
        site = load_scenario({**env, "faults": faults})
        Site(site)  # loads the structure and lays out the site: catches what only physics can tell
    except ConfigError as exc:
        raise UsageError(str(exc).replace("env.faults.", "failures.")) from None
    return site


def _suite(command: str, cfg: DictConfig) -> Suite | None:
    """The ``suite=`` of a benchmark, its scenarios given the command line's observation settings
    and (unless ``failures=none``) its faults."""
    if cfg.get("suite") is None:
        return None
    if command != "benchmark":
        raise UsageError(f"suite: only arl benchmark runs a suite (got arl {command})")
    if cfg.get("structure") is not None or cfg.structure_file is not None:
        raise UsageError("structure: a suite's scenarios name their own structures (drop structure= or suite=)")
    faults = None
    if cfg.failures.name != "none":
        faults = OmegaConf.to_container(cfg.failures, resolve=True)
        faults.pop("name")
    try:
        suite = load_suite(OmegaConf.to_container(cfg.suite, resolve=True), OmegaConf.to_container(cfg.env.obs, resolve=True), faults)
    except (ConfigError, StructureError) as exc:
        raise UsageError(str(exc)) from None
    for scenario in suite.scenarios:
        try:
            Site(scenario.site)  # what only the layout can tell (an arm too short for the structure)
        except (ConfigError, StructureError) as exc:
            raise UsageError(f"suite {suite.name}: scenarios.{scenario.name}: {exc}") from None
    return suite


def _chosen_params(cfg: DictConfig, suite: Suite | None) -> dict[str, dict[str, Any]]:
    """The methods' parameters chosen for the job's suite, or with ``params=SUITE`` for that suite
    outside it (a single scenario, a sweep); {} with neither."""
    if cfg.get("params") is None:
        return suite.params if suite is not None else {}
    if suite is not None:
        raise UsageError("params: a suite brings its own chosen parameters (drop params= or suite=)")
    try:
        return suite_params(str(cfg.params))
    except ConfigError as exc:
        raise UsageError(f"params: {exc}") from None


def _sweep(command: str, cfg: DictConfig, site: SiteConfig) -> Sweep | None:
    """The ``sweep=`` of a benchmark, every level of which is checked on the scenario."""
    if cfg.get("sweep") is None:
        return None
    if command != "benchmark":
        raise UsageError(f"sweep: only arl benchmark runs a sweep (got arl {command})")
    if cfg.get("suite") is not None:
        raise UsageError("sweep: a sweep runs on one scenario (drop suite= or sweep=)")
    try:
        sweep = load_sweep(OmegaConf.to_container(cfg.sweep, resolve=True))
        sweep.levels(site)
    except ConfigError as exc:
        raise UsageError(str(exc)) from None
    return sweep


def _checkpoint_obs(checkpoint: Path, site: SiteConfig, cfg: DictConfig, command: str) -> tuple[SiteConfig, Suite | None]:
    """The scenario (and suite) with the observation settings a learned agent's checkpoint was
    trained with: an agent sees only the layout it knows, and no method but a learned one reads
    observations."""
    try:
        obs = read_checkpoint(checkpoint)["meta"]["site"]["obs"]
    except ConfigError as exc:
        raise UsageError(str(exc)) from None
    try:
        with open_dict(cfg):
            for key, value in obs.items():
                cfg.env.obs[key] = value
        return load_scenario(site, obs=obs), _suite(command, cfg)
    except (ConfigError, OmegaConfBaseException) as exc:
        raise UsageError(f"checkpoint: {checkpoint}: its observation settings do not fit this version ({exc})") from None


def _team_size_skips(checkpoint: Path, suite: Suite | None) -> dict[str, str]:
    """The suite scenarios a checkpoint of independent networks cannot play (another team size),
    with the reason; an error when that is all of them."""
    meta = read_checkpoint(checkpoint)["meta"]
    if suite is None:
        return {}
    skip = team_size_skips(suite, meta["algo"], meta["n_agents"], meta["algo_cfg"].get("share_params", True))
    if len(skip) == len(suite.scenarios):
        raise UsageError(f"suite {suite.name}: {meta['algo']} can play none of its scenarios ({next(iter(skip.values()))})")
    return skip


def _default_output(command: str, cfg: DictConfig) -> Path:
    what = "-".join(cfg.algos) if command == "benchmark" else cfg.algo.name
    where = f"suite-{cfg.suite.name}" if cfg.get("suite") is not None else cfg.env.name
    if cfg.get("sweep") is not None:
        where = f"sweep-{cfg.sweep.name}-{where}"
    tail = f"{where}-{cfg.failures.name}-{what}-seed{cfg.eval.seed}"
    return Path("outputs") / command / (f"{tail}.gif" if command == "render" else tail)


def build_job(command: str, cfg: DictConfig, job_num: int | None = None) -> Job:
    """Validate a composed config for ``command``; raise :class:`UsageError` on the first problem."""
    site = _site_config(cfg)
    suite = _suite(command, cfg)
    with open_dict(cfg):  # the recorded config names the structure used (a group choice, file or generator spec)
        cfg.env.structure = site.structure
    if command == "benchmark":
        names = list(cfg.algos)
        if not names:
            raise UsageError("algos: give at least one method")
        for i, name in enumerate(names):
            if name not in ALGORITHMS:
                raise UsageError(f"algos[{i}]: {name!r} unknown (allowed: {', '.join(ALGORITHMS)})")
    else:
        names = [cfg.algo.name]
    algos = []
    chosen = _chosen_params(cfg, suite)
    for name in names:
        params = {**_algo_params(cfg, name), **chosen.get(name, {})}
        algorithm_config(name, params, prefix="algo" if command != "benchmark" else f"algo/{name}")
        algos.append((name, params))
    learned = [name for name, _ in algos if ALGORITHMS[name].learns]
    checkpoint = Path(cfg.checkpoint) if cfg.checkpoint is not None else None
    skip: dict[str, str] = {}
    if learned and checkpoint is not None and command not in ("train", "tune"):
        site, suite = _checkpoint_obs(checkpoint, site, cfg, command)
    if command in ("train", "tune"):
        if not learned:
            learners = ", ".join(n for n, spec in ALGORITHMS.items() if spec.learns)
            raise UsageError(f"algo: {names[0]!r} does not learn (arl {command} takes: {learners})")
    elif learned:
        if checkpoint is None:
            raise UsageError(f"checkpoint: required for the learned algorithm {learned[0]!r} (a .pt file from arl train)")
        if len(learned) > 1:
            raise UsageError(f"algos: one checkpoint can serve only one learned algorithm, got {', '.join(learned)}")
        skip = _team_size_skips(checkpoint, suite)
        for scenario in [site] if suite is None else [s.site for s in suite.scenarios if s.name not in skip]:
            try:
                make_policy(learned[0], dict(algos)[learned[0]], checkpoint, scenario)
            except ConfigError as exc:
                raise UsageError(f"{'' if suite is None else f'suite scenario {scenario.name}: '}{exc}") from None
    ev = build(EvalConfig, OmegaConf.to_container(cfg.eval, resolve=True), "eval")
    if command == "train":
        return _train_job(cfg, site, algos[0], job_num)
    if command == "tune":
        return _tune_job(cfg, site, algos[0])
    if cfg.resume is not None:
        return _resumed_benchmark(command, cfg, site, algos, ev, checkpoint, suite, skip)
    output = Path(cfg.output) if cfg.output is not None else _default_output(command, cfg)
    if job_num is not None and cfg.output is not None:
        output = output / str(job_num) if command != "render" else output.with_name(f"{output.stem}-{job_num}{output.suffix}")
    if not isinstance(cfg.overwrite, bool):
        raise UsageError(f"overwrite: must be true or false, got {cfg.overwrite!r}")
    if not cfg.overwrite:
        if command == "render" and output.exists():
            raise UsageError(f"output: {output} exists (pass overwrite=true to replace it)")
        if command != "render" and output.is_dir() and any(output.iterdir()):
            raise UsageError(f"output: {output} exists and is not empty (pass overwrite=true to write into it)")
    return Job(command, site, algos, ev.episodes, ev.seed, ev.progress, output, cfg.overwrite, cfg, checkpoint, suite=suite,
               sweep=_sweep(command, cfg, site), skip=skip)


RUN_KEYS = ("output", "overwrite", "resume")  # config keys that name where a job writes, not what it measures


def _resumed_benchmark(command: str, cfg: DictConfig, site: SiteConfig, algos: list, ev: EvalConfig,
                       checkpoint: Path | None, suite: Suite | None, skip: dict[str, str]) -> Job:
    """A suite or sweep benchmark that continues in the folder of an interrupted one: the same
    configuration (all but where it writes), its finished scenarios or levels read back."""
    sweep = _sweep(command, cfg, site)
    if command != "benchmark" or (suite is None and sweep is None):
        raise UsageError("resume: continues an interrupted suite or sweep benchmark (give suite= or sweep=), or an arl train run")
    folder = Path(cfg.resume)
    saved_path = folder / "config.yaml"
    if not saved_path.is_file():
        raise UsageError(f"resume: {saved_path} not found (give the output folder of an arl benchmark run)")
    saved = OmegaConf.to_container(OmegaConf.load(saved_path), resolve=True)
    now = OmegaConf.to_container(cfg, resolve=True)
    for key in sorted(set(saved) | set(now)):
        if key not in RUN_KEYS and saved.get(key) != now.get(key):
            raise UsageError(f"resume: {key} differs from the run in {folder} (continue it with the same settings)")
    return Job(command, site, algos, ev.episodes, ev.seed, ev.progress, folder, True, cfg, checkpoint, suite=suite,
               sweep=sweep, skip=skip, resume=folder)


def _train_settings(cfg: DictConfig) -> tuple[TrainConfig, dict[str, Any]]:
    """The validated ``train`` section (with the run's ``seed``) and reward terms of a training job;
    marks ``reward.name`` of ``cfg`` as modified where the terms differ from the shipped reward's."""
    section = OmegaConf.to_container(cfg.train, resolve=True)
    if "seed" in section:
        raise UsageError("train.seed: not a train field; the run's seed is the top-level seed=N")
    train_cfg = build(TrainConfig, {**section, "seed": check_value(TrainConfig, "seed", cfg.seed, "seed")}, "train")
    terms = OmegaConf.to_container(cfg.reward.terms, resolve=True)
    try:
        reward_transform(terms)
    except ConfigError as exc:
        raise UsageError(str(exc)) from None
    _mark_modified_reward(cfg, terms)
    return train_cfg, terms


def _mark_modified_reward(cfg: DictConfig, terms: dict[str, Any]) -> None:
    """Rename ``reward.name`` to ``NAME-modified`` when overrides changed the terms of the shipped
    reward ``NAME``, so the recorded ``config.yaml`` and the default run folder do not name a
    reward the run did not use."""
    shipped_file = config_file(cfg.reward.name, "reward")
    if shipped_file.is_file() and (OmegaConf.to_container(OmegaConf.load(shipped_file), resolve=True) or {}).get("terms") != terms:
        cfg.reward.name = f"{cfg.reward.name}-modified"


def _tune_job(cfg: DictConfig, site: SiteConfig, algo: tuple[str, dict[str, Any]]) -> Job:
    """``arl tune``: the search space (checked against the learner's fields and value ranges) and
    the trials' training settings."""
    name, params = algo
    if cfg.get("tune") is None:
        raise UsageError(f"tune: give a search space, tune=NAME (allowed: {', '.join(shipped('tune'))}) or a .yaml path")
    fixed = set(dict(ALGORITHMS[name].defaults))
    fields = {f.name for f in dataclasses.fields(ALGORITHMS[name].config)} - fixed
    try:
        spec = load_tune(OmegaConf.to_container(cfg.tune, resolve=True), fields)
        for d in spec.space:  # the range's ends and every choice must be values the learner accepts
            for value in d.choices or ((int(d.low), int(d.high)) if d.integer else (d.low, d.high)):
                algorithm_config(name, {**params, d.name: value}, prefix=f"tune {spec.name}: space")
    except ConfigError as exc:
        raise UsageError(str(exc)) from None
    train_cfg, terms = _train_settings(cfg)
    output = Path(cfg.output) if cfg.output is not None else Path("outputs") / "tune" / f"{spec.name}-{name}-{site.name}"
    return Job("tune", site, [algo], train_cfg.eval_episodes, train_cfg.seed, train_cfg.progress, output, cfg.overwrite, cfg,
               train=train_cfg, reward_terms=terms, tune=spec)


def _train_job(cfg: DictConfig, site: SiteConfig, algo: tuple[str, dict[str, Any]], job_num: int | None) -> Job:
    train_cfg, terms = _train_settings(cfg)
    mode = cfg.logger.wandb.mode
    if mode not in ("offline", "online", "disabled"):
        raise UsageError(f"logger.wandb.mode: {mode!r} not allowed (allowed: offline, online, disabled)")
    resume = Path(cfg.resume) if cfg.resume is not None else None
    if resume is not None:
        if not last_checkpoint(resume).is_file():
            raise UsageError(f"resume: {last_checkpoint(resume)} not found (give the folder of an arl train run)")
        output = resume
    else:
        tail = f"{algo[0]}-{site.name}-{cfg.reward.name}-seed{train_cfg.seed}"
        output = Path(cfg.output) if cfg.output is not None else Path("outputs") / "train" / tail
        if job_num is not None and cfg.output is not None:
            output = output / str(job_num)
        if not cfg.overwrite and output.is_dir() and any(output.iterdir()):
            raise UsageError(f"output: {output} exists and is not empty (pass overwrite=true, or resume={output})")
    return Job("train", site, [algo], train_cfg.eval_episodes, train_cfg.seed, train_cfg.progress, output, cfg.overwrite, cfg,
               resume=resume, train=train_cfg, reward_terms=terms)


def _loggers(job: Job) -> list:
    loggers = [CSVLogger(exp_name="logs", log_dir=str(job.output))]
    mode = job.config.logger.wandb.mode
    if mode != "disabled":
        from torchrl.record.loggers import WandbLogger

        loggers.append(
            WandbLogger(exp_name=job.output.name, offline=mode == "offline", save_dir=str(job.output), project=job.config.logger.wandb.project)
        )
    return loggers


def _resume_command(job: Job) -> str:
    """The command line that continues this run: its own overrides, with ``resume=`` its folder."""
    given = HydraConfig.get().overrides.task if HydraConfig.initialized() else []
    kept = [o for o in given if o.partition("=")[0].lstrip("+~") not in ("resume", "output", "overwrite")]
    return shlex.join(["arl", "train", *kept, f"resume={job.output}"])


def _start_output(job: Job) -> None:
    """Create the job's output folder and record its resolved ``config.yaml`` there, and the host
    it runs on (:mod:`arl.provenance`)."""
    job.output.mkdir(parents=True, exist_ok=True)
    (job.output / "config.yaml").write_text(OmegaConf.to_yaml(job.config, resolve=True))
    record_machine(job.output)


def run_train(job: Job) -> None:
    """Train (or resume) a learning algorithm and report its final evaluation. Stopped by SIGINT or
    SIGTERM, it says where the checkpoint is and how to continue, and exits with 130 or 143."""
    name, params = job.algos[0]
    created = not job.output.exists()
    _start_output(job)
    try:
        trainer = Trainer(job.site, name, algorithm_config(name, params), job.reward_terms, job.train, job.output, loggers=[])
        trainer.loggers = _loggers(job)  # after the checks: a wandb run of a refused job would outlive its folder
    except ConfigError as exc:  # what only the learner can check (e.g. the team sizes it trains on)
        if created:  # a run folder of nothing; one given with resume= or overwrite= is kept as it was
            shutil.rmtree(job.output, ignore_errors=True)
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    if job.resume is not None:
        trainer.load(last_checkpoint(job.resume))
    checkpoint = last_checkpoint(job.output)
    try:
        state = trainer.train()
    except Interrupted as stop:
        if stop.saved:
            print(f"\nstopped by {stop} at iteration {stop.iteration}: checkpoint saved to {checkpoint}")
        elif stop.iteration is not None:
            print(f"\nstopped at once by a second {stop}: {checkpoint} (iteration {stop.iteration}) is the last complete checkpoint")
        else:
            print(f"\nstopped at once by a second {stop}, before the first checkpoint")
        if stop.iteration is not None:
            print(f"continue with: {_resume_command(job)}")
        raise SystemExit(stop.exit_code) from None
    except TrainingError as exc:
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(1) from None
    finally:
        for logger in trainer.loggers:
            if hasattr(logger, "experiment") and hasattr(logger.experiment, "finish"):
                logger.experiment.finish()
        where = f"scenario distribution {job.train.scenarios}" if job.train.scenarios else job.site.name
        training_curves(job.output, job.output / "curves.png", title=f"{name} on {where}")
    print(
        f"{name} on {where}: {state.iteration} iterations, {state.frames} frames, {state.wall_s:.0f} s; "
        f"best evaluation {'normalized censored TCT' if job.train.scenarios else 'censored TCT'} {state.best_score:.3g}; "
        f"checkpoints in {job.output / 'checkpoints'}"
    )
    if state.iteration < job.train.iterations:
        print(f"time budget of {job.train.time_budget:g} s spent at iteration {state.iteration} of {job.train.iterations}; "
              f"continue with: {_resume_command(job)}")


def run_tune(job: Job) -> None:
    """Run (or continue) a tuning study and report its best parameters (``arl/tune.py``)."""
    name, params = job.algos[0]
    _start_output(job)
    study, best = run_study(job.tune, job.site, name, params, job.reward_terms, job.train, job.output)
    states = [t.state.name.lower() for t in study.get_trials(deepcopy=False)]
    print(f"study {study.study_name}: " + ", ".join(f"{states.count(s)} {s}" for s in sorted(set(states))))
    if best is None:
        print("no trial completed")
        return
    print(f"best selection score {study.best_value:.4g} with {best}; wrote {job.output / f'{name}_tuned.yaml'} and trials.csv")


# ---------------------------------------------------------------------- commands
def run_job(job: Job) -> None:
    """Carry out a validated job."""
    if job.command == "train":
        run_train(job)
        return
    if job.command == "tune":
        run_tune(job)
        return
    if job.command == "render":
        name, params = job.algos[0]
        policy = make_policy(name, params, job.checkpoint, job.site)
        core = EnvCore(job.site)
        policy.reset(job.seed)
        frames = write_episode_gif(core, lambda tr: policy.act(decision_context(core.site, tr, policy.needs_errands)), job.output, seed=job.seed)
        print(f"wrote {job.output} ({frames} frames, {name} on {job.site.name})")
        return
    _start_output(job)
    if job.suite is not None:
        run_suite(job, job.suite)
        return
    if job.sweep is not None:
        run_sweep(job, job.sweep)
        return
    result = _evaluate_all(job, job.site, job.output)
    print(result["table"])
    written = "metrics.json, episodes.csv, table.md, config.yaml" + (", benchmark.png" if job.command == "benchmark" else "")
    print(f"\nwrote {written} to {job.output}")


def _evaluate_all(job: Job, site: SiteConfig, out: Path) -> dict:
    """Every method of the job on ``site`` (a learned one unless it skips the scenario), on the
    job's seeds; results (and a benchmark's chart) written to ``out``."""
    played = [(name, params) for name, params in job.algos if not (ALGORITHMS[name].learns and site.name in job.skip)]
    if job.resume is not None:
        done = read_finished(out, [name for name, _ in played], job.episodes)
        if done is not None:
            return {"evaluations": done}
    evaluations = [
        evaluate(site, name, lambda n=name, p=params: make_policy(n, p, job.checkpoint, site), job.episodes, job.seed, job.progress)
        for name, params in played
    ]
    if not evaluations:
        return {"evaluations": []}
    result = write_results(out, evaluations, site.name)
    if job.command == "benchmark":
        bar_chart(result["summaries"], out / "benchmark.png", title=f"{site.name}, failures={job.config.failures.name}")
    return {**result, "evaluations": evaluations}


def run_suite(job: Job, suite: Suite) -> None:
    """Benchmark every method on every scenario of ``suite`` (results in ``output/SCENARIO/``),
    then the aggregate and the leverage table (``suite.json``, ``suite.md``)."""
    results = {}
    for scenario in suite.scenarios:
        results[scenario.name] = _evaluate_all(job, scenario.site, job.output / scenario.name)["evaluations"]
        print(f"{scenario.name}: done" + (f" ({job.skip[scenario.name]})" if scenario.name in job.skip else ""))
    print(write_suite(job.output, suite, results, job.skip))
    print(f"\nwrote suite.json, suite.md, config.yaml and one folder per scenario to {job.output}")


def run_sweep(job: Job, sweep: Sweep) -> None:
    """Benchmark every method at every level of ``sweep`` (results in ``output/AXIS/LEVEL/``),
    then the curves (``sweep.csv``, ``sweep.md``, ``AXIS.png``)."""
    results, played = [], []  # played: (scenario, its evaluations); each axis's scenario-as-is level is played once
    for axis, value, site in sweep.levels(job.site):
        out = job.output / level_folder(axis, value)
        same = next((e for s, e in played if s == site), None)
        evaluations = _evaluate_all(job, site, out)["evaluations"] if same is None else same
        if same is not None:
            write_results(out, evaluations, site.name)
        played.append((site, evaluations))
        results.append((axis, value, evaluations))
        print(f"{axis.name} = {value:g}: done" + (" (the same scenario as an earlier level)" if same is not None else ""))
    print(write_sweep(job.output, sweep, results))
    print(f"\nwrote sweep.csv, sweep.md, one figure per axis, config.yaml and one folder per level to {job.output}")


# ---------------------------------------------------------------------- entry
def _split_sweeps(overrides: list[str]) -> list[list[str]]:
    """Cartesian product of comma-separated override values (Hydra's basic sweep syntax)."""
    choices = []
    for o in overrides:
        key, eq, value = o.partition("=")
        if eq and "," in value and not value.strip().startswith("["):
            choices.append([f"{key}={v}" for v in value.split(",")])
        else:
            choices.append([o])
    return [list(c) for c in itertools.product(*choices)]


def _names_file_or_spec(value: str) -> bool:
    """Whether a ``structure=`` value names a file or a generator spec rather than a shipped structure."""
    return "/" in value or value.endswith((".yaml", ".yml")) or value.startswith(SPEC_PREFIX)


def _rewrite_structure_paths(overrides: list[str]) -> list[str]:
    """``structure=path/to/file.yaml`` or ``structure=gen:FAMILY/...`` -> ``structure_file=...`` (a
    shipped name stays a group choice)."""
    out = []
    for o in overrides:
        key, eq, value = o.partition("=")
        out.append(f"structure_file={value}" if key == "structure" and eq and _names_file_or_spec(value) else o)
    return out


def _check_group_choice(overrides: list[str]) -> None:
    for o in overrides:
        key, _, value = o.partition("=")
        if key in GROUPS and value not in shipped(key):
            tail = f"; or a path to a .yaml file, or {SPEC_PREFIX}FAMILY/NAME:VALUE/..." if key == "structure" else ""
            raise UsageError(f"{key}: {value!r} unknown (allowed: {', '.join(shipped(key))}{tail})")


def _compose(overrides: list[str]) -> DictConfig:
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONFIG_ROOT), version_base=None):
        try:
            return compose(config_name="config", overrides=overrides)
        except (HydraException, OmegaConfBaseException) as exc:
            first = str(exc).strip().splitlines()[0]
            raise UsageError(f"bad override: {first}") from None


def validate_command_line(command: str, overrides: list[str], multirun: bool) -> None:
    """Compose and validate every run of a command line before Hydra starts any of them."""
    runs = _split_sweeps(overrides) if multirun else [overrides]
    for i, run in enumerate(runs):
        _check_group_choice(run)
        build_job(command, _compose(run), job_num=i if multirun else None)


def _hydra_entry(command: str) -> None:
    import hydra

    @hydra.main(version_base=None, config_path=str(CONFIG_ROOT), config_name="config")
    def task(cfg: DictConfig) -> None:
        hc = HydraConfig.get()
        num = hc.job.num if hc.mode.name == "MULTIRUN" else None
        try:
            job = build_job(command, cfg, job_num=num)
        except (UsageError, ConfigError, StructureError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            raise SystemExit(2) from None
        run_job(job)

    task()


def run_collect(folders: list[str]) -> int:
    """``arl collect DIR [DIR ...]``: each folder's results in one table (``arl/collect.py``)."""
    if not folders:
        print("usage: arl collect DIR [DIR ...]  (the output folder of a multirun, a suite or a sweep)", file=sys.stderr)
        return 2
    for folder in folders:
        try:
            print(collect(Path(folder)))
        except FileNotFoundError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        print(f"\nwrote collected.csv and collected.md to {folder}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "collect":
        return run_collect(argv[1:])
    if not argv or argv[0] not in COMMANDS:
        print(f"usage: arl {{{','.join(COMMANDS)},collect}} [-m] [key=value ...]\n\n{__doc__}", file=sys.stderr)
        return 2
    command, rest = argv[0], argv[1:]
    multirun = any(a in ("-m", "--multirun") for a in rest)
    rest = _rewrite_structure_paths(rest)
    overrides = [a for a in rest if not a.startswith("-")]
    try:
        validate_command_line(command, overrides, multirun)
    except (UsageError, ConfigError, StructureError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    sys.argv = [f"arl {command}", *rest]
    _hydra_entry(command)
    return 0


if __name__ == "__main__":
    sys.exit(main())
