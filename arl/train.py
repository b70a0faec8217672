"""Training runner for the learning algorithms: collect, replay, update, evaluate, log, checkpoint.

One iteration collects ``train.steps_per_env`` decision epochs from each of ``train.n_envs`` sites
(a batched env, so one policy call serves all their robots), adds them to the replay buffer, and
runs ``updates_per_batch`` DQN updates. Every iteration starts fresh episodes
(``reset_at_each_iter``), which is what makes a checkpoint at an iteration boundary complete:
networks, target networks, optimizer, replay buffer, exploration state, RNG states, the env's
episode counters and the run's counters (``last.pt``). A resumed run therefore equals an
uninterrupted one. ``best.pt`` (best evaluation so far) holds only the policy, to ship and evaluate.
Evaluation uses the one harness of ``arl.evaluation`` on seeds disjoint from the training seeds.

Stops keep that property. During :meth:`Trainer.train`, SIGINT and SIGTERM only request a stop:
the iteration under way finishes (its collection, update and any evaluation due), ``last.pt`` is
written at that boundary and :class:`Interrupted` is raised. Stopping before the update instead
would need the RNG streams and episode counters rewound to before the collection; finishing the
iteration costs at most one iteration of waiting and makes the checkpoint exact. A second signal
stops at once, without writing: the last complete ``last.pt`` stays (saves are atomic).
``train.time_budget`` ends the run at the first boundary past that many wall seconds of this
process's training (a resumed run starts a fresh budget), with ``last.pt`` written, and returns.
"""

from __future__ import annotations

import dataclasses
import math
import random
import signal
import threading
import time
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any, Callable, Iterator, Mapping

import numpy as np
import torch
from tensordict.nn import TensorDictModuleBase
from torchrl.collectors import Collector
from torchrl.record.loggers import CSVLogger
from tqdm import tqdm

from .algos.collection import single_threaded
from .algos.learned import LearnedPolicy
from .algos.learner import EnvDims, Learner, TrainingError
from .demonstration import DEMO_ROBOTS, DEMO_SCENARIOS, Demonstrated
from .envs.codes import Event
from .envs.config import ConfigError, SiteConfig, config_to_dict
from .envs.keys import AGENT_PRESENT, AGENT_REWARD, event_key, reward_term_key
from .envs.scenarios import ScenarioDistribution, load_scenario_distribution
from .envs.schema import param
from .envs.torchrl_env import ConstructionTorchEnv
from .evaluation import evaluate
from .registry import ALGORITHMS, make_policy
from .suite import load_suite, team_size_skips
from .transforms import with_reward

CHECKPOINT_VERSION = 1
TRAIN_SEED_OFFSET = 1_000_003  # training episode seeds come from (seed + offset, env, episode)
DEMONSTRATORS = tuple(name for name, spec in ALGORITHMS.items() if not spec.learns)


class Interrupted(Exception):
    """Training stopped on a signal. ``saved``: ``last.pt`` was written at the iteration boundary
    where it stopped; otherwise (a second signal) it stopped at once and ``last.pt`` is the last
    one written before. ``iteration``: the iteration ``last.pt`` holds (None: there is none)."""

    def __init__(self, signum: int, saved: bool, iteration: int | None) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum, self.saved, self.iteration = signum, saved, iteration

    @property
    def exit_code(self) -> int:
        """The shell's status for a process ended by this signal: 130 (SIGINT), 143 (SIGTERM)."""
        return 128 + self.signum


class StopRequest:
    """While entered (in the main thread), SIGINT and SIGTERM set :attr:`signum` instead of raising
    wherever the interpreter happens to be (inside torch or tensordict code an exception gets
    wrapped or lost); the previous handlers come back on exit. A second signal raises
    ``KeyboardInterrupt`` at once."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.signum: int | None = None  # the latest signal received
        self.count = 0
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> "StopRequest":
        if threading.current_thread() is threading.main_thread():
            self._previous = {s: signal.signal(s, self._handle) for s in self.SIGNALS}
        return self

    def __exit__(self, *exc: object) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)
        self._previous = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:  # noqa: ARG002 (signal handler signature)
        self.signum, self.count = signum, self.count + 1
        if self.count > 1:
            raise KeyboardInterrupt


@dataclass
class TrainConfig:
    n_envs: int = param(8, ge=1, le=4096)  # sites stepped together
    steps_per_env: int = param(32, ge=1, le=10**6)  # decision epochs per site per iteration
    iterations: int = param(100, ge=1, le=10**9)  # collection + update rounds
    eval_every: int = param(25, ge=1, le=10**9)  # iterations between evaluations
    eval_episodes: int = param(5, ge=1, le=10**6)  # episodes per evaluation
    eval_seed: int = param(10_000, ge=0, le=2**31)  # harness seed (disjoint from training)
    checkpoint_every: int = param(25, ge=1, le=10**9)  # iterations between checkpoints
    time_budget: float = param(0.0, ge=0.0, le=math.inf)  # wall s of this call, then stop at a boundary (0: none)
    seed: int = param(0, ge=0, le=2**31)  # seeds networks, exploration and training episodes
    threads: int = param(0, ge=0, le=1024)  # torch intra-op threads of the updates (0: torch's default)
    progress: bool = True  # progress bar
    scenarios: str | None = None  # a scenario distribution (configs/scenario_distribution/): each training episode draws its scenario; None: the scenario itself
    eval_scenarios: int = param(4, ge=1, le=10**4)  # with scenarios (and no eval_suite): evaluations play this many scenarios drawn from it with eval_seed; best.pt is chosen on their mean normalized TCT
    eval_suite: str | None = None  # a suite with split: selection (configs/suite/, e.g. selection) whose scenarios the evaluations play instead of drawn ones, with this run's observation and decision settings (independent networks: those of its team size); best.pt is chosen on their mean normalized TCT
    keep_evaluated: bool = False  # also keep the policy of every evaluation (checkpoints/eval_FRAMES.pt) for model selection after the run
    demonstrator: str | None = param(None, choices=DEMONSTRATORS)  # a rule-based method that drives demo_sites of the sites (arl/demonstration.py); None: none
    demo_sites: int = param(1, ge=1, le=4096)  # with demonstrator: the sites it drives (the first ones of the batch)
    demo_frames: int = param(0, ge=0, le=10**12)  # with demonstrator: demonstrate in the collections that start before this many frames (0: the whole run)
    demo_scenarios: str = param("all", choices=DEMO_SCENARIOS)  # with demonstrator: demonstrate in every episode (all) or only in those with heavy carriers (heavy)
    demo_robots: str = param("all", choices=DEMO_ROBOTS)  # with demonstrator: every robot of a demonstrated episode follows it (all) or only the heavy carriers (heavy)


_SAME_ON_RESUME = ("n_envs", "steps_per_env", "eval_episodes", "eval_seed", "seed", "scenarios", "eval_scenarios", "eval_suite",
                   "demonstrator", "demo_sites", "demo_frames", "demo_scenarios", "demo_robots")


@dataclass
class RunState:
    iteration: int = 0
    frames: int = 0
    episodes: int = 0  # training episodes finished
    updates: int = 0
    best_score: float = math.inf  # lowest selection score seen in evaluation (censored TCT; normalized with train.scenarios or train.eval_suite)
    last_eval: float = math.nan  # selection score of the latest evaluation
    wall_s: float = 0.0


def validation_sites(site: SiteConfig, algo: str, cfg: TrainConfig, scenarios: ScenarioDistribution | None,
                     shared: bool) -> list[SiteConfig]:
    """The scenarios a run's evaluations play: ``train.eval_suite``'s (a suite with ``split:
    selection``, never one that decides or reports), or ``train.eval_scenarios`` drawn from
    ``train.scenarios`` with ``train.eval_seed``, or the training scenario itself. A suite's
    scenarios take the run's observation and decision settings (what sizes the networks, as a
    drawn scenario does); independent networks (not ``shared``) play only those of the run's team
    size."""
    if cfg.eval_suite is None:
        if scenarios is None:
            return [site]
        return [scenarios.sample(np.random.default_rng([cfg.eval_seed, i]), like=site) for i in range(cfg.eval_scenarios)]
    fixed = config_to_dict(site)
    try:
        suite = load_suite(cfg.eval_suite, obs=fixed["obs"], decision=fixed["decision"])
    except ConfigError as exc:
        raise ConfigError(f"train.eval_suite: {exc}") from None
    if suite.split != "selection":
        raise ConfigError(f"train.eval_suite: {cfg.eval_suite} has split: {suite.split} (allowed: a suite with "
                          f"split: selection, e.g. selection)")
    skip = team_size_skips(suite, algo, site.n_robots, shared)
    if len(skip) == len(suite.scenarios):
        sizes = ", ".join(str(n) for n in sorted({s.site.n_robots for s in suite.scenarios}))
        raise ConfigError(f"train.eval_suite: no scenario of {cfg.eval_suite} has this run's {site.n_robots} robots "
                          f"(its team sizes: {sizes}; independent networks play only their own)")
    return [s.site for s in suite.scenarios if s.name not in skip]


class Trainer:
    """Trains one learning algorithm on one scenario and keeps its run folder."""

    def __init__(
        self,
        site: SiteConfig,
        algo_name: str,
        algo_cfg: Any,
        reward_terms: Mapping[str, Mapping[str, Any]],
        train_cfg: TrainConfig,
        run_dir: Path,
        loggers: list | None = None,
    ) -> None:
        self.site, self.algo_name, self.algo_cfg = site, algo_name, algo_cfg
        self.reward_terms, self.cfg, self.run_dir = dict(reward_terms), train_cfg, Path(run_dir)
        if train_cfg.threads:  # collection always runs on one (algos/collection.py)
            torch.set_num_threads(train_cfg.threads)
        torch.manual_seed(train_cfg.seed)
        np.random.seed(train_cfg.seed)
        random.seed(train_cfg.seed)
        learner = ALGORITHMS[algo_name].learner
        # no device (the simulation is on the CPU in any case): the Collector then does not cast
        # every step's data to a storing device (about 4% of collection time); the data are the same
        scenarios = load_scenario_distribution(train_cfg.scenarios) if train_cfg.scenarios else None
        env = ConstructionTorchEnv(site, batch_size=(train_cfg.n_envs,), device=None, scenarios=scenarios)
        self.eval_sites = validation_sites(site, algo_name, train_cfg, scenarios, getattr(algo_cfg, "share_params", True))
        normalized = scenarios is not None or train_cfg.eval_suite is not None  # scenarios of different sizes
        self.score_key = "tct_censored_normalized_mean" if normalized else "tct_censored_mean"
        self.env = with_reward(env, self.reward_terms, team=learner.team_reward)
        self.env.set_seed(train_cfg.seed + TRAIN_SEED_OFFSET)
        self.dims = EnvDims.of(self.env.base_env.core, self.env.full_action_spec_unbatched)
        self.algo: Learner = learner(algo_cfg, self.dims)
        self.collect_policy = self._demonstrated(self.algo.collect_policy, env, scenarios)
        self.state = RunState()
        self.saved_iteration: int | None = None  # the iteration last.pt holds
        self._resume: dict | None = None
        self.loggers = loggers if loggers is not None else [CSVLogger(exp_name="logs", log_dir=str(self.run_dir))]
        self.on_evaluation: Callable[[RunState], None] | None = None  # called with the state after each evaluation

    def _demonstrated(self, policy: TensorDictModuleBase, env: ConstructionTorchEnv,
                      scenarios: ScenarioDistribution | None) -> TensorDictModuleBase:
        """``policy``, or with ``train.demonstrator`` the :class:`Demonstrated` policy over it
        (the method with its shipped settings, which are its config's defaults)."""
        cfg, demo_weight = self.cfg, getattr(self.algo_cfg, "demo_weight", 0.0)
        if cfg.demonstrator is None:
            if demo_weight:
                raise ConfigError(f"algo.demo_weight: {demo_weight:g} needs demonstrations (set train.demonstrator)")
            return policy
        if cfg.demo_sites > cfg.n_envs:
            raise ConfigError(f"train.demo_sites: must be at most train.n_envs ({cfg.n_envs}), got {cfg.demo_sites}")
        heavy = self.site.fleet.n_heavy > 0 if scenarios is None else scenarios.heavy_fleets
        for field in ("demo_scenarios", "demo_robots"):
            if getattr(cfg, field) == "heavy" and not heavy:
                raise ConfigError(f"train.{field}: heavy demonstrates only fleets with heavy carriers, and this run has none "
                                  "(env.fleet.n_heavy, or a train.scenarios distribution that draws some)")
        return Demonstrated(policy, env, lambda: make_policy(cfg.demonstrator), cfg.demo_sites, cfg.demo_scenarios,
                            cfg.demo_robots)

    # ------------------------------------------------------------------ checkpoints
    def meta(self) -> dict:
        """What a checkpoint needs to rebuild the networks: algorithm, config, sizes, scenario."""
        return {
            "version": CHECKPOINT_VERSION,
            "algo": self.algo_name,
            "algo_cfg": dataclasses.asdict(self.algo_cfg),
            "n_agents": self.dims.n_agents,
            "n_obs": self.dims.n_obs,
            "n_actions": self.dims.n_actions,
            "state_size": self.dims.state_size,
            "site": config_to_dict(self.site),
            "reward_terms": self.reward_terms,
            "train_cfg": dataclasses.asdict(self.cfg),
        }

    def save(self, path: Path, full: bool = True) -> None:
        """Write a checkpoint atomically (a crash never leaves half a file). ``full`` makes it
        resumable; otherwise it holds only what evaluation needs (small enough to ship)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        blob = {"meta": self.meta(), "policy": self.algo.actor_state(), "state": dataclasses.asdict(self.state)}
        if full:
            blob.update(self._training_state())
        tmp = path.with_suffix(".tmp")
        with record_checksums(not full):
            torch.save(blob, tmp)
        tmp.replace(path)
        if path == last_checkpoint(self.run_dir):
            self.saved_iteration = self.state.iteration

    def _training_state(self) -> dict:
        return {
            "learner": self.algo.state_dict(),
            "rng": {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()},
            "episodes": self.env.base_env._episodes.copy(),
        }

    def load(self, path: Path) -> None:
        """Restore everything :meth:`save` wrote; refuse a checkpoint of another configuration."""
        blob = read_checkpoint(path)
        if "buffer" in blob:  # the layout before the learner interface (issue 9)
            raise TrainingError(f"checkpoint {path}: written by an older ARL-DTA (before the learner interface); start a new run")
        if "learner" not in blob:
            raise TrainingError(f"checkpoint {path}: holds only the policy; resume from checkpoints/last.pt")
        mine = self.meta()
        saved = {**blob["meta"],  # fields added since the checkpoint was written: their defaults
                 "algo_cfg": {**dataclasses.asdict(type(self.algo_cfg)()), **blob["meta"]["algo_cfg"]},
                 "train_cfg": {**dataclasses.asdict(TrainConfig()), **blob["meta"]["train_cfg"]}}
        for key in ("algo", "algo_cfg", "n_agents", "n_obs", "n_actions", "site", "reward_terms"):
            if saved[key] != mine[key]:
                raise TrainingError(f"checkpoint {path}: its {key} differs from this run's (resume with the same config)")
        for key in _SAME_ON_RESUME:  # what shapes the data stream and the meaning of best_score
            if saved["train_cfg"][key] != mine["train_cfg"][key]:
                raise TrainingError(f"checkpoint {path}: its train.{key} differs from this run's "
                                    f"({saved['train_cfg'][key]!r}, not {mine['train_cfg'][key]!r})")
        self.algo.load_state_dict(blob["learner"])
        self._resume = {"rng": blob["rng"], "episodes": blob["episodes"]}
        self.state = RunState(**blob["state"])
        if Path(path).resolve() == last_checkpoint(self.run_dir).resolve():
            self.saved_iteration = self.state.iteration

    def _restore_streams(self) -> None:
        """Put back the RNG states and episode counters of a loaded checkpoint. Called once the
        collector exists, because building it resets the env and runs the policy once."""
        resume = self._resume
        if resume is None:
            return
        torch.set_rng_state(resume["rng"]["torch"])
        np.random.set_state(resume["rng"]["numpy"])
        random.setstate(resume["rng"]["python"])
        self.env.base_env._episodes[:] = resume["episodes"]
        self._resume = None

    # ------------------------------------------------------------------ loop
    def _log(self, metrics: Mapping[str, float]) -> None:
        for logger in self.loggers:
            for name, value in metrics.items():
                logger.log_scalar(name, float(value), step=self.state.frames)

    def _update(self) -> dict[str, float]:
        metrics = self.algo.update()
        self.state.updates = self.algo.updates
        return metrics

    def evaluate(self, episodes: int | None = None) -> dict:
        """Greedy policy through the shared harness on the evaluation seeds: its summary, or with
        ``train.scenarios`` or ``train.eval_suite`` the mean of the summaries over the scenarios of
        :func:`validation_sites`."""
        policy = LearnedPolicy(self.algo.actor())
        summaries = [evaluate(site, self.algo_name, lambda: policy, episodes or self.cfg.eval_episodes, self.cfg.eval_seed,
                              progress=False).summary() for site in self.eval_sites]
        if len(summaries) == 1:
            return summaries[0]
        with warnings.catch_warnings():  # a figure no scenario has (TCT of none finished) stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            return {k: float(np.nanmean([s[k] for s in summaries])) for k, v in summaries[0].items() if isinstance(v, float)}

    def train(self) -> RunState:
        """Run (or continue) training to ``train.iterations``, or until ``train.time_budget`` is
        spent (then the state returned is short of them); ``last.pt`` holds the state returned.
        Raises :class:`Interrupted` on SIGINT or SIGTERM (see the module doc)."""
        if self.state.iteration >= self.cfg.iterations:
            return self.state
        with StopRequest() as stop:
            try:
                return self._train(stop)
            except Interrupted:
                raise
            except BaseException as exc:
                if stop.count > 1:  # also when a library turned the KeyboardInterrupt into its own error
                    raise Interrupted(stop.signum, False, self.saved_iteration) from exc
                raise

    def _train(self, stop: StopRequest) -> RunState:
        cfg = self.cfg
        began = time.perf_counter()
        remaining = cfg.iterations - self.state.iteration
        frames_per_batch = cfg.n_envs * cfg.steps_per_env
        collector = Collector(
            self.env,
            self.collect_policy,
            frames_per_batch=frames_per_batch,
            total_frames=frames_per_batch * remaining,
            reset_at_each_iter=True,
            auto_register_policy_transforms=False,
        )
        self._restore_streams()
        self._demonstrate()
        bar = tqdm(total=cfg.iterations, initial=self.state.iteration, disable=not cfg.progress, desc=f"{self.algo_name} {self.site.name}")
        start = time.perf_counter() - self.state.wall_s
        try:
            for data in single_threaded(collector):
                self.algo.observe(data)
                self.state.frames += data.numel()
                metrics = self._update()
                self.state.iteration += 1
                self.state.wall_s = time.perf_counter() - start
                metrics.update(self._collection_metrics(data))
                self.state.episodes += int(metrics["train/episodes_done"])
                progress = self.algo.progress()
                metrics.update(progress)
                metrics["train/frames_per_s"] = self.state.frames / max(self.state.wall_s, 1e-9)
                evaluated = self.state.iteration % cfg.eval_every == 0 or self.state.iteration == cfg.iterations
                if evaluated:
                    summary = self.evaluate()
                    metrics.update({
                        "eval/tct_censored": summary["tct_censored_mean"], "eval/ec": summary["ec_mean"], "eval/sr": summary["sr"],
                        "eval/tct_censored_normalized": summary["tct_censored_normalized_mean"],
                        "eval/task_success": summary["task_success_mean"],
                    })
                    self.state.last_eval = summary[self.score_key]
                    if cfg.keep_evaluated:
                        self.save(evaluated_checkpoint(self.run_dir, self.state.frames), full=False)
                    if summary[self.score_key] < self.state.best_score:
                        self.state.best_score = summary[self.score_key]
                        self.save(self.run_dir / "checkpoints" / "best.pt", full=False)
                self._log(metrics)
                if evaluated and self.on_evaluation is not None:  # may raise to end the run (a pruned tuning trial)
                    self.on_evaluation(self.state)
                bar.update(1)
                bar.set_postfix(
                    frames=self.state.frames,
                    episodes=self.state.episodes,
                    ret=f"{metrics['train/return_per_step']:.3f}",
                    **{k.removeprefix("train/"): f"{v:.2f}" for k, v in progress.items()},
                    fps=f"{metrics['train/frames_per_s']:.0f}",
                    tct=f"{self.state.last_eval:.1f}",
                )
                stopping = stop.signum is not None and self.state.iteration < cfg.iterations
                if self.state.iteration % cfg.checkpoint_every == 0 or stopping:
                    self.save(last_checkpoint(self.run_dir))
                if stopping:
                    raise Interrupted(stop.signum, True, self.state.iteration)
                if cfg.time_budget and time.perf_counter() - began >= cfg.time_budget:
                    break
                self._demonstrate()
        finally:
            bar.close()
            collector.shutdown()
        self.save(last_checkpoint(self.run_dir))
        return self.state

    def _demonstrate(self) -> None:
        """Switch the demonstrator off for the next collection once ``train.demo_frames`` are collected."""
        if isinstance(self.collect_policy, Demonstrated):
            self.collect_policy.active = not self.cfg.demo_frames or self.state.frames < self.cfg.demo_frames

    def _collection_metrics(self, data) -> dict[str, float]:
        nxt = data.get("next")
        present = data.get(AGENT_PRESENT, None)  # a padded env: means over the robots only
        mean = (lambda x: x.mean()) if present is None else (lambda x: x[present].mean())  # noqa: E731
        out = {"train/return_per_step": float(mean(nxt.get(AGENT_REWARD)))}
        for name in self.reward_terms:
            out[f"reward/{name}"] = float(mean(nxt.get(reward_term_key(name))))
        done = nxt.get("done").squeeze(-1)
        out["train/episodes_done"] = float(done.sum())
        out["train/blocks_per_step"] = float(nxt.get(event_key(Event.TASKS_COMPLETED)).sum(-2).mean())
        return out


def last_checkpoint(run_dir: str | Path) -> Path:
    """The full, resumable checkpoint of a run folder."""
    return Path(run_dir) / "checkpoints" / "last.pt"


def evaluated_checkpoint(run_dir: str | Path, frames: int) -> Path:
    """The policy-only checkpoint ``train.keep_evaluated`` writes at the evaluation after ``frames`` frames."""
    return Path(run_dir) / "checkpoints" / f"eval_{frames:09d}.pt"


@contextmanager
def record_checksums(on: bool) -> Iterator[None]:
    """``torch.save`` writes a CRC32 of each record inside the block only if ``on`` (the setting is
    restored after). Computing them took most of the time of writing a resumable checkpoint (the
    replay buffer: 170 MB after 12,800 frames of ``site10x100``, up to 650 MB); those are rewritten
    every ``checkpoint_every`` iterations, replaced atomically, and ``torch.load`` does not check
    the CRCs. Checkpoints for evaluation and shipping keep them."""
    before = torch.serialization.get_crc32_options()
    torch.serialization.set_crc32_options(on)
    try:
        yield
    finally:
        torch.serialization.set_crc32_options(before)


def read_checkpoint(path: str | Path) -> dict:
    """Load a checkpoint file, with a clear error when it is missing or not one of ours."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"checkpoint: {path} not found")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # noqa: BLE001 - any unreadable file gets the same one-line error
        raise ConfigError(f"checkpoint: {path} is not a readable checkpoint ({type(exc).__name__})") from None
    if not isinstance(blob, dict) or blob.get("meta", {}).get("version") != CHECKPOINT_VERSION:
        raise ConfigError(f"checkpoint: {path} is not an ARL-DTA checkpoint of version {CHECKPOINT_VERSION}")
    return blob
