"""Task success: every accepted task ends exactly one way (completed, lost to a fault, given up,
still held), counted in the site state; normalized TCT is TCT over the scenario's lower bound."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from arl.envs.config import load_scenario
from arl.envs.site import Site, Status
from arl.evaluation import evaluate
from arl.registry import make_policy

from conftest import run_random

FAILURES = Path(__file__).resolve().parents[1] / "configs" / "failures"
HEAVY = {"downtime_fraction": 0.3, "permanent_fraction": 0.2}


def _faults(name: str) -> dict:
    """The fault fields of a ``configs/failures/`` scenario."""
    data = yaml.safe_load((FAILURES / f"{name}.yaml").read_text())
    return {k: v for k, v in data.items() if k not in ("defaults", "name")}


def _accounted(site: Site) -> tuple[int, int]:
    """(claims, completed + lost to faults + given up + held now) of a site."""
    m = site.episode_metrics()
    parts = m["tasks_completed"] + m["tasks_lost_fault"] + m["tasks_lost_give_up"] + m["tasks_held"]
    return int(m["claims"]), int(parts)


def _claim(site: Site, robot: int) -> int:
    """Robot ``robot`` accepts its first offer, every other idle robot waits; return the block."""
    act = site.actions
    actions = np.full(site.n, act.cont)
    actions[site.needs_decision] = act.wait
    actions[robot] = 0
    assert site.state.mask[robot, 0]
    task = int(site.state.offers[robot, 0])
    site.step(actions)
    assert site.state.task[robot] == task
    return task


def test_claims_are_completed_lost_or_held_after_every_step_under_faults():
    site = Site(load_scenario("site_small", faults=HEAVY))
    seen = {"fault": 0, "held": 0, "conflicts": 0}

    def check(s: Site) -> None:
        claims, parts = _accounted(s)
        assert claims == parts
        seen["held"] = max(seen["held"], int((s.state.task >= 0).sum()))

    for seed in range(4):
        run_random(site, seed=seed, check=check)
        seen["fault"] += int(site.state.lost_fault)
        seen["conflicts"] += int(site.state.conflicts)
    assert seen["fault"] > 0 and seen["held"] > 0 and seen["conflicts"] > 0  # every way was exercised


@pytest.mark.parametrize("failures", ["downtime20", "permanent10", "combined"])
def test_invariant_and_task_success_per_episode_with_fault_configs(failures):
    cfg = load_scenario("site_small", faults=_faults(failures))
    for method in ("ptq", "greedy"):
        for r in evaluate(cfg, method, lambda: make_policy(method), 3, seed=2, progress=False).rows:
            lost = r["tasks_lost_fault"] + r["tasks_lost_give_up"] + r["tasks_held"]
            assert r["claims"] == r["tasks_completed"] + lost
            assert r["tasks_completed"] == r["blocks_placed"]
            assert r["task_success"] == r["tasks_completed"] / r["claims"]
            assert r["tasks_held"] == 0 or not r["success"]  # a finished structure leaves nothing held


def test_truncation_leaves_held_tasks():
    site = Site(load_scenario("site_small", episode={"time_limit": 15.0}))
    run_random(site, seed=0)
    m = site.episode_metrics()
    assert site.truncated and m["tasks_held"] > 0
    assert m["task_success"] == m["tasks_completed"] / m["claims"] < 1.0
    assert math.isnan(m["tct"]) and math.isnan(m["tct_normalized"])


def test_no_claims_no_task_success(small_site):
    small_site.reset(0)
    m = small_site.episode_metrics()
    assert m["claims"] == 0 and math.isnan(m["task_success"])


def test_a_won_tie_is_one_claim_and_the_loss_a_conflict(small_site):
    small_site.reset(1)
    task = small_site.state.offers[0, 0]
    slots = [int(np.flatnonzero(small_site.state.offers[r] == task)[0]) for r in range(small_site.n)]
    small_site.step(np.array(slots))
    assert small_site.state.claims == 1 and small_site.state.conflicts == small_site.n - 1


def test_give_up_loses_a_held_task_once_and_an_errand_without_one_none(small_site):
    small_site.reset(2)
    _claim(small_site, 0)
    small_site.give_up(0)
    assert small_site.state.lost_give_up == 1 and small_site.state.gave_up == 1
    small_site.give_up(0)  # idle now: nothing held, nothing lost
    assert small_site.state.lost_give_up == 1 and small_site.state.gave_up == 2
    assert _accounted(small_site) == (1, 1)


def test_robot_going_down_loses_its_task_once(small_site):
    small_site.reset(3)
    _claim(small_site, 1)
    small_site.state.battery[1] = 0.0
    small_site.check_battery()
    assert small_site.state.status[1] == Status.DEAD and small_site.state.lost_fault == 1
    small_site.check_battery()  # already down
    assert small_site.state.lost_fault == 1 and small_site.state.lost_give_up == 0
    assert _accounted(small_site) == (1, 1)


def test_normalized_tct_is_tct_over_the_scenario_lower_bound(small_site):
    run_random(small_site, seed=3)
    m = small_site.episode_metrics()
    bound = small_site.scenario.completion_lower_bound()
    assert small_site.terminated and m["lower_bound"] == bound > 0
    assert m["tct_normalized"] == m["tct"] / bound and m["tct_normalized"] > 1.0
    assert m["task_success"] == pytest.approx(1.0 - (m["tasks_lost_fault"] + m["tasks_lost_give_up"]) / m["claims"])
