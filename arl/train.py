"""Training runner for the learning algorithms: collect, replay, update, evaluate, log, checkpoint.

One iteration collects ``train.steps_per_env`` decision epochs from each of ``train.n_envs`` sites
(a batched env, so one policy call serves all their robots), adds them to the replay buffer, and
runs ``updates_per_batch`` DQN updates. Every iteration starts fresh episodes
(``reset_at_each_iter``), which is what makes a checkpoint at an iteration boundary complete:
networks, target networks, optimizer, replay buffer, exploration state, RNG states, the env's
episode counters and the run's counters (``last.pt``). A resumed run therefore equals an
uninterrupted one. ``best.pt`` (best evaluation so far) holds only the policy, to ship and evaluate.
Evaluation uses the one harness of ``arl.evaluation`` on seeds disjoint from the training seeds.
"""

from __future__ import annotations

import dataclasses
import math
import random
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import torch
from torchrl.collectors import Collector
from torchrl.data import TensorDictReplayBuffer
from torchrl.record.loggers import CSVLogger
from tqdm import tqdm

from .algos.iql import IQLConfig
from .algos.learned import LearnedPolicy
from .collection import collection_policy, single_threaded
from .envs.config import ConfigError, SiteConfig, config_to_dict
from .envs.keys import AGENT_REWARD, event_key, reward_term_key
from .envs.torchrl_env import ConstructionTorchEnv
from .evaluation import evaluate
from .registry import ALGORITHMS
from .replay import CompactTensorStorage
from .transforms import with_reward

CHECKPOINT_VERSION = 1
TRAIN_SEED_OFFSET = 1_000_003  # training episode seeds come from (seed + offset, env, episode)


class TrainingError(RuntimeError):
    """Training cannot go on (non-finite loss or gradient, bad checkpoint)."""


@dataclass
class TrainConfig:
    n_envs: int = field(default=8, metadata={"range": (1, 4096)})  # sites stepped together
    steps_per_env: int = field(default=32, metadata={"range": (1, 10**6)})  # decision epochs per site per iteration
    iterations: int = field(default=100, metadata={"range": (1, 10**9)})  # collection + update rounds
    eval_every: int = field(default=25, metadata={"range": (1, 10**9)})  # iterations between evaluations
    eval_episodes: int = field(default=5, metadata={"range": (1, 10**6)})  # episodes per evaluation
    eval_seed: int = field(default=10_000, metadata={"range": (0, 2**31)})  # harness seed (disjoint from training)
    checkpoint_every: int = field(default=25, metadata={"range": (1, 10**9)})  # iterations between checkpoints
    seed: int = field(default=0, metadata={"range": (0, 2**31)})  # seeds networks, exploration and training episodes
    threads: int = field(default=0, metadata={"range": (0, 1024)})  # torch intra-op threads of the updates (0: torch's default)
    progress: bool = True  # progress bar


@dataclass
class RunState:
    iteration: int = 0
    frames: int = 0
    episodes: int = 0  # training episodes finished
    updates: int = 0
    best_score: float = math.inf  # lowest censored TCT seen in evaluation
    last_eval: float = math.nan  # censored TCT of the latest evaluation
    wall_s: float = 0.0


class Trainer:
    """Trains one learning algorithm on one scenario and keeps its run folder."""

    def __init__(
        self,
        site: SiteConfig,
        algo_name: str,
        algo_cfg: IQLConfig,
        reward_terms: Mapping[str, Mapping[str, Any]],
        train_cfg: TrainConfig,
        run_dir: Path,
        loggers: list | None = None,
    ) -> None:
        self.site, self.algo_name, self.algo_cfg = site, algo_name, algo_cfg
        self.reward_terms, self.cfg, self.run_dir = dict(reward_terms), train_cfg, Path(run_dir)
        if train_cfg.threads:  # collection always runs on one (arl/collection.py)
            torch.set_num_threads(train_cfg.threads)
        torch.manual_seed(train_cfg.seed)
        np.random.seed(train_cfg.seed)
        random.seed(train_cfg.seed)
        learner = ALGORITHMS[algo_name].learner
        self.env = with_reward(ConstructionTorchEnv(site, batch_size=(train_cfg.n_envs,)), self.reward_terms, team=learner.team_reward)
        self.env.set_seed(train_cfg.seed + TRAIN_SEED_OFFSET)
        base = self.env.base_env
        core = base.core
        self.algo = learner(algo_cfg, base.n_agents, core.obs.size, core.sites[0].actions.n, self.env.full_action_spec_unbatched, core.obs.state_size)
        self.optimizer = torch.optim.Adam(self.algo.loss.parameters(), lr=algo_cfg.lr)
        self.buffer = TensorDictReplayBuffer(storage=CompactTensorStorage(algo_cfg.buffer_size), batch_size=algo_cfg.batch_size)
        self.state = RunState()
        self._resume: dict | None = None
        self.loggers = loggers if loggers is not None else [CSVLogger(exp_name="logs", log_dir=str(self.run_dir))]

    # ------------------------------------------------------------------ checkpoints
    def meta(self) -> dict:
        """What a checkpoint needs to rebuild the networks: algorithm, config, sizes, scenario."""
        base = self.env.base_env
        return {
            "version": CHECKPOINT_VERSION,
            "algo": self.algo_name,
            "algo_cfg": dataclasses.asdict(self.algo_cfg),
            "n_agents": base.n_agents,
            "n_obs": base.core.obs.size,
            "n_actions": base.core.sites[0].actions.n,
            "site": config_to_dict(self.site),
            "reward_terms": self.reward_terms,
            "train_cfg": dataclasses.asdict(self.cfg),
        }

    def save(self, path: Path, full: bool = True) -> None:
        """Write a checkpoint atomically (a crash never leaves half a file). ``full`` makes it
        resumable; otherwise it holds only what evaluation needs (small enough to ship)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        blob = {"meta": self.meta(), "policy": self.algo.qnet.state_dict(), "state": dataclasses.asdict(self.state)}
        if full:
            blob.update(self._training_state())
        tmp = path.with_suffix(".tmp")
        torch.save(blob, tmp)
        tmp.replace(path)

    def _training_state(self) -> dict:
        return {
            "loss": self.algo.loss.state_dict(),
            "exploration": self.algo.exploration.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "buffer": self.buffer.state_dict(),
            "rng": {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()},
            "episodes": self.env.base_env._episodes.copy(),
        }

    def load(self, path: Path) -> None:
        """Restore everything :meth:`save` wrote; refuse a checkpoint of another configuration."""
        blob = read_checkpoint(path)
        if "buffer" not in blob:
            raise TrainingError(f"checkpoint {path}: holds only the policy; resume from checkpoints/last.pt")
        mine = self.meta()
        for key in ("algo", "algo_cfg", "n_agents", "n_obs", "n_actions", "site", "reward_terms"):
            if blob["meta"][key] != mine[key]:
                raise TrainingError(f"checkpoint {path}: its {key} differs from this run's (resume with the same config)")
        self.algo.qnet.load_state_dict(blob["policy"])
        self.algo.loss.load_state_dict(blob["loss"])
        self.algo.exploration.load_state_dict(blob["exploration"])
        self.optimizer.load_state_dict(blob["optimizer"])
        self.buffer.load_state_dict(blob["buffer"])
        self._resume = {"rng": blob["rng"], "episodes": blob["episodes"]}
        self.state = RunState(**blob["state"])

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
        cfg = self.algo_cfg
        losses = []
        params = list(self.algo.loss.parameters())
        for _ in range(cfg.updates_per_batch):
            batch = self.buffer.sample()
            loss = self.algo.loss(batch)["loss"]
            if not torch.isfinite(loss):
                raise TrainingError(f"non-finite loss {loss.item()} at update {self.state.updates} (key 'loss')")
            self.optimizer.zero_grad()
            loss.backward()
            norm = torch.nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
            if not torch.isfinite(norm):
                raise TrainingError(f"non-finite gradient norm at update {self.state.updates} (key 'grad_norm')")
            self.optimizer.step()
            self.algo.target.step()
            self.state.updates += 1
            losses.append(loss.item())
        return {"train/loss": float(np.mean(losses)), "train/grad_norm": float(norm)}

    def evaluate(self, episodes: int | None = None) -> dict:
        """Greedy policy through the shared harness on the evaluation seeds."""
        policy = LearnedPolicy(self.algo.qnet)
        result = evaluate(self.site, self.algo_name, lambda: policy, episodes or self.cfg.eval_episodes, self.cfg.eval_seed, progress=False)
        return result.summary()

    def train(self) -> RunState:
        """Run (or continue) training to ``train.iterations``; Ctrl-C saves a checkpoint first."""
        cfg = self.cfg
        remaining = cfg.iterations - self.state.iteration
        if remaining <= 0:
            return self.state
        frames_per_batch = cfg.n_envs * cfg.steps_per_env
        collector = Collector(
            self.env,
            collection_policy(self.algo.explore),
            frames_per_batch=frames_per_batch,
            total_frames=frames_per_batch * remaining,
            reset_at_each_iter=True,
            auto_register_policy_transforms=False,
        )
        self._restore_streams()
        bar = tqdm(total=cfg.iterations, initial=self.state.iteration, disable=not cfg.progress, desc=f"{self.algo_name} {self.site.name}")
        start = time.perf_counter() - self.state.wall_s
        try:
            for data in single_threaded(collector):
                self.buffer.extend(data.reshape(-1))
                self.state.frames += data.numel()
                self.algo.exploration.step(data.numel())
                metrics = self._update()
                self.state.iteration += 1
                self.state.wall_s = time.perf_counter() - start
                metrics.update(self._collection_metrics(data))
                self.state.episodes += int(metrics["train/episodes_done"])
                metrics["train/epsilon"] = float(self.algo.exploration.eps)
                metrics["train/frames_per_s"] = self.state.frames / max(self.state.wall_s, 1e-9)
                if self.state.iteration % cfg.eval_every == 0 or self.state.iteration == cfg.iterations:
                    summary = self.evaluate()
                    metrics.update({"eval/tct_censored": summary["tct_censored_mean"], "eval/ec": summary["ec_mean"], "eval/sr": summary["sr"]})
                    self.state.last_eval = summary["tct_censored_mean"]
                    if summary["tct_censored_mean"] < self.state.best_score:
                        self.state.best_score = summary["tct_censored_mean"]
                        self.save(self.run_dir / "checkpoints" / "best.pt", full=False)
                self._log(metrics)
                bar.update(1)
                bar.set_postfix(
                    frames=self.state.frames,
                    episodes=self.state.episodes,
                    ret=f"{metrics['train/return_per_step']:.3f}",
                    eps=f"{metrics['train/epsilon']:.2f}",
                    fps=f"{metrics['train/frames_per_s']:.0f}",
                    tct=f"{self.state.last_eval:.1f}",
                )
                if self.state.iteration % cfg.checkpoint_every == 0:
                    self.save(last_checkpoint(self.run_dir))
        except KeyboardInterrupt:
            self.save(last_checkpoint(self.run_dir))
            raise
        finally:
            bar.close()
            collector.shutdown()
        self.save(last_checkpoint(self.run_dir))
        return self.state

    def _collection_metrics(self, data) -> dict[str, float]:
        nxt = data.get("next")
        out = {"train/return_per_step": float(nxt.get(AGENT_REWARD).mean())}
        for name in self.reward_terms:
            out[f"reward/{name}"] = float(nxt.get(reward_term_key(name)).mean())
        done = nxt.get("done").squeeze(-1)
        out["train/episodes_done"] = float(done.sum())
        out["train/blocks_per_step"] = float(nxt.get(event_key("tasks_completed")).sum(-2).mean())
        return out


def last_checkpoint(run_dir: str | Path) -> Path:
    """The full, resumable checkpoint of a run folder."""
    return Path(run_dir) / "checkpoints" / "last.pt"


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
