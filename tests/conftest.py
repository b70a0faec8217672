import os

os.environ.setdefault("WANDB_MODE", "disabled")
os.environ.setdefault("WANDB_SILENT", "true")

import numpy as np
import pytest

from arl.algos.baselines.random import random_legal
from arl.envs.config import load_scenario
from arl.envs.site import Site


@pytest.fixture
def small_site() -> Site:
    return Site(load_scenario("site_small"))


def run_random(site: Site, seed: int = 0, max_steps: int = 10_000, check=None) -> int:
    """Run one random-policy episode, calling ``check(site)`` after every step; return steps."""
    rng = np.random.default_rng(seed)
    site.reset(seed)
    steps = 0
    while not (site.terminated or site.truncated) and steps < max_steps:
        site.step(random_legal(site.state.mask, rng))
        steps += 1
        if check is not None:
            check(site)
    return steps


@pytest.fixture
def random_episode():
    return run_random


def pytest_configure(config):
    np.seterr(all="raise", under="ignore")
