"""B sites plus their observation builder: the engine behind both env APIs (rewards are computed
outside, from the event signals, by ``arl.envs.rewards``).

:class:`BatchCore` runs B sites of one scenario on a shared :class:`~arl.envs.store.SiteStore`,
so a step of all of them is one lock-step physics pass and one vectorized observation pass (the
TorchRL env with ``batch_size=(B,)``); :class:`EnvCore` is the same engine for one site (the
PettingZoo env, the evaluation harness, rendering); :class:`MixtureCore` gives each of B sites a
new scenario drawn from a distribution at every reset (training the generalist agents). All three
share the sizes an agent's networks depend on: ``n_robots``, ``n_actions``, ``obs_size``,
``state_size``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .codes import EVENT_NAMES
from .config import SiteConfig, slow_heavy_carriers
from .observation import OWN_FEATURES, ObservationBuilder
from .site import Site, episode_ends, step_sites
from .store import SiteStore
from .structure import Structure, load_structure

if TYPE_CHECKING:
    from .scenarios import ScenarioDistribution


@dataclass
class Transition:
    """What a reset or step returns, as numpy arrays over robots, with a leading site axis
    (``(R, ...)``) from :class:`BatchCore` and without one from :class:`EnvCore`."""

    observation: np.ndarray  # (n, obs_size) float32
    action_mask: np.ndarray  # (n, n_actions) bool
    state: np.ndarray  # (state_size,) float32
    events: dict[str, np.ndarray]  # name -> (n,) float32
    terminated: bool | np.ndarray  # (R,) bool when batched
    truncated: bool | np.ndarray
    present: np.ndarray | None = None  # (n,) bool: which agent slots hold a robot (a padded MixtureCore only)

    def row(self, i: int) -> Transition:
        """Site ``i`` of a batched transition."""
        return Transition(
            observation=self.observation[i],
            action_mask=self.action_mask[i],
            state=self.state[i],
            events={k: v[i] for k, v in self.events.items()},
            terminated=bool(self.terminated[i]),
            truncated=bool(self.truncated[i]),
            present=None if self.present is None else self.present[i],
        )


class BatchCore:
    """B sites of one scenario on one store, turned into observations and masks."""

    padded = False  # every agent slot holds a robot (see MixtureCore)

    def __init__(self, cfg: SiteConfig, structure: Structure | None = None, n_sites: int = 1) -> None:
        self.cfg = cfg
        self.store = SiteStore(cfg, structure if structure is not None else load_structure(cfg.structure), n_sites)
        self.sites = [Site(cfg, store=self.store, row=b) for b in range(n_sites)]
        self.obs = ObservationBuilder(self.store, self.sites)
        self.n_sites, self.n_robots = n_sites, cfg.n_robots
        self.n_actions, self.obs_size, self.state_size = self.store.scenario.actions.n, self.obs.size, self.obs.state_size

    def slot_layout(self) -> tuple[np.ndarray, np.ndarray]:
        """The observation's candidate-slot and context indices (``ObservationBuilder.slot_layout``)."""
        return self.obs.slot_layout()

    def speed_column(self) -> int | None:
        """The observation index of the robot's relative speed (``ObservationBuilder.speed_column``),
        which tells its class; None where it cannot (the heavy carriers are not slower)."""
        return self.obs.speed_column() if slow_heavy_carriers(self.cfg) else None

    def _transition(self, rows: np.ndarray, counters: np.ndarray) -> Transition:
        """The transition of the sites at ``rows`` whose event counters are ``counters``
        ``(len(rows), len(EVENT_NAMES), n_robots)``."""
        terminated, truncated = episode_ends(self.store, rows)
        events = np.ascontiguousarray(counters.transpose(1, 0, 2), dtype=np.float32)  # (events, R, n)
        return Transition(
            observation=self.obs.observe(rows),
            action_mask=self.store.mask[rows],
            state=self.obs.state(rows),
            events=dict(zip(EVENT_NAMES, events)),
            terminated=terminated,
            truncated=truncated,
        )

    def reset(self, rows: Sequence[int] | np.ndarray, seeds: Sequence[int | None]) -> Transition:
        """Start new episodes at ``rows`` with the given seeds."""
        rows = np.asarray(rows, dtype=np.int64)
        for b, seed in zip(rows, seeds):
            self.sites[b].reset(seed)
        return self._transition(rows, np.zeros((len(rows), len(EVENT_NAMES), self.cfg.n_robots)))

    def step(self, rows: Sequence[int] | np.ndarray, actions: np.ndarray) -> Transition:
        """Apply ``actions[i]`` (one per robot) at ``rows[i]`` and advance those sites together."""
        rows = np.asarray(rows, dtype=np.int64)
        return self._transition(rows, step_sites(self.store, self.sites, rows, actions))


class EnvCore:
    """Runs one :class:`Site` and turns its state into observations and masks."""

    def __init__(self, cfg: SiteConfig, structure: Structure | None = None) -> None:
        self.cfg = cfg
        self.batch = BatchCore(cfg, structure, 1)
        self.site = self.batch.sites[0]
        self.obs = self.batch.obs

    def reset(self, seed: int | None = None) -> Transition:
        return self.batch.reset([0], [seed]).row(0)

    def step(self, actions: np.ndarray) -> Transition:
        return self.batch.step([0], np.asarray(actions)[None]).row(0)


class MixtureCore:
    """B sites, each of which plays a scenario drawn from ``scenarios`` at every reset, with the
    candidate slots and observation settings of ``cfg`` (what sizes the agents' networks). Site
    ``b``'s scenario is drawn from the seed of its episode, so episodes are reproducible. Each site
    runs on its own one-site :class:`BatchCore` (building one takes about 2 ms), so a step costs B
    small steps instead of one batched pass.

    The env has ``n_robots`` = the largest team the distribution draws. When it draws several team
    sizes, it is *padded*: a site of ``m`` robots fills agent slots ``0 .. m-1``; the other slots
    are absent, with a zero observation, zero events and ``continue`` as their only legal action,
    and ``present`` (in every transition) says which slots hold a robot, so that a learner
    excludes the absent ones from its loss. Only a learner that shares one network across robots
    can train on it (a robot's slot then carries no identity)."""

    def __init__(self, cfg: SiteConfig, scenarios: ScenarioDistribution, n_sites: int = 1) -> None:
        self.cfg, self.scenarios = cfg, scenarios
        self.n_sites, self.n_robots = n_sites, max(scenarios.team_sizes)
        self.padded = len(scenarios.team_sizes) > 1
        base = BatchCore(dataclasses.replace(cfg, n_robots=self.n_robots))  # every row's core until its first reset
        self._cores = [base] * n_sites
        first = self._cores[0]
        self.n_actions, self.obs_size, self.state_size = first.n_actions, first.obs_size, first.state_size
        self._continue = first.store.scenario.actions.cont
        self._present = [np.arange(self.n_robots)[None] < m for m in range(self.n_robots + 1)]  # (1, n) by team size

    @property
    def sites(self) -> list[Site]:
        """The site of every row (a new object after each reset of that row)."""
        return [core.sites[0] for core in self._cores]

    def slot_layout(self) -> tuple[np.ndarray, np.ndarray]:
        """The observation's candidate-slot and context indices (the same for every draw)."""
        return self._cores[0].slot_layout()

    def speed_column(self) -> int | None:
        """The observation index of the robot's relative speed (the same for every draw); None
        where some draw's heavy carriers are not slower than its standard robots."""
        return self._cores[0].obs.speed_column() if self.scenarios.slow_heavy else None

    def _draw(self, seed: int | None) -> BatchCore:
        return BatchCore(self.scenarios.sample(np.random.default_rng(seed), like=self.cfg))

    def _pad(self, tr: Transition) -> Transition:
        """A one-site transition of ``m`` robots over all ``n_robots`` agent slots."""
        m, n = tr.observation.shape[1], self.n_robots
        if not self.padded:
            return tr
        present = self._present[m]
        observation = np.zeros((1, n, tr.observation.shape[2]), dtype=tr.observation.dtype)
        observation[:, :m] = tr.observation
        mask = np.zeros((1, n, tr.action_mask.shape[2]), dtype=bool)
        mask[:, :m] = tr.action_mask
        mask[:, m:, self._continue] = True
        events = {}
        for k, v in tr.events.items():
            events[k] = np.zeros((1, n), dtype=v.dtype)
            events[k][:, :m] = v
        own = OWN_FEATURES * m  # the global state: each robot's own features, then the site's
        state = np.zeros((1, self.state_size), dtype=tr.state.dtype)
        state[:, :own] = tr.state[:, :own]
        state[:, OWN_FEATURES * n:] = tr.state[:, own:]
        return Transition(observation, mask, state, events, tr.terminated, tr.truncated, present)

    @staticmethod
    def _stack(parts: list[Transition]) -> Transition:
        return Transition(
            observation=np.concatenate([p.observation for p in parts]),
            action_mask=np.concatenate([p.action_mask for p in parts]),
            state=np.concatenate([p.state for p in parts]),
            events={k: np.concatenate([p.events[k] for p in parts]) for k in parts[0].events},
            terminated=np.concatenate([p.terminated for p in parts]),
            truncated=np.concatenate([p.truncated for p in parts]),
            present=None if parts[0].present is None else np.concatenate([p.present for p in parts]),
        )

    def reset(self, rows: Sequence[int] | np.ndarray, seeds: Sequence[int | None]) -> Transition:
        """Draw a scenario for each of ``rows`` from its seed and start its episode."""
        parts = []
        for b, seed in zip(np.asarray(rows, dtype=np.int64).tolist(), seeds):
            self._cores[b] = self._draw(seed)
            parts.append(self._pad(self._cores[b].reset([0], [seed])))
        return self._stack(parts)

    def step(self, rows: Sequence[int] | np.ndarray, actions: np.ndarray) -> Transition:
        """Apply ``actions[i]`` at ``rows[i]``, one site after another (an absent slot's action
        is dropped)."""
        parts = []
        for b, a in zip(np.asarray(rows, dtype=np.int64).tolist(), np.asarray(actions)):
            core = self._cores[b]
            parts.append(self._pad(core.step([0], a[None, : core.n_robots])))
        return self._stack(parts)
