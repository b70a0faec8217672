"""The paper's hierarchical reward terms as pure functions of the per-robot event signals.

``R = tau + t + c``: task completion ``tau`` per own completed task, time efficiency ``-k dt`` per
elapsed simulated second, collaboration ``lam x progress`` (team or individual credit), plus our
optional energy penalty ``-mu x joules``. They only use arithmetic, so they work on numpy arrays and
torch tensors alike; the env's own reward and the TorchRL reward transforms both call them.
"""

from __future__ import annotations

from typing import Any, Mapping

from .config import RewardWeights


def task_completion(tasks_completed: Any, tau: float = 1.0) -> Any:
    """+tau for each task the robot completed in the step."""
    return tau * tasks_completed


def time_efficiency(elapsed: Any, k: float = 0.01) -> Any:
    """-k per simulated second that the step took."""
    return -k * elapsed


def collaboration(progress: Any, lam: float = 10.0) -> Any:
    """+lam per share of the structure completed (by the team or by the robot, per credit)."""
    return lam * progress


def energy_penalty(energy: Any, mu: float = 0.0) -> Any:
    """-mu per joule the robot used in the step."""
    return -mu * energy


def hierarchical_reward(events: Mapping[str, Any], weights: RewardWeights) -> Any:
    """The env's own per-robot reward ``tau + t + c`` with the given weights."""
    progress = events["team_progress"] if weights.credit == "team" else events["progress"]
    return (
        task_completion(events["tasks_completed"], weights.tau)
        + time_efficiency(events["elapsed"], weights.k)
        + collaboration(progress, weights.lam)
    )
