import pytest

from arl.envs.config import ConfigError, load_scenario, scenario_names
from arl.envs.site import Site


def test_scenarios():
    assert {"site10x100", "site_small", "site50x1000"} <= set(scenario_names())
    cfg = load_scenario("site10x100")
    assert cfg.n_robots == 10 and cfg.structure == "box5x5x4"
    assert load_scenario("site50x1000").n_robots == 50


def test_overrides_are_nested_and_copied():
    cfg = load_scenario("site_small", n_robots=5, faults={"downtime_fraction": 0.2})
    assert cfg.n_robots == 5 and cfg.faults.downtime_fraction == 0.2
    again = load_scenario(cfg, decision={"n_candidates": 2})
    assert again.decision.n_candidates == 2 and cfg.decision.n_candidates == 4


@pytest.mark.parametrize(
    "overrides,message",
    [
        ({"n_robots": -1}, "env.n_robots: must be >= 1, got -1"),
        ({"n_robots": 0}, "env.n_robots: must be >= 1"),
        ({"faults": {"downtime_fraction": 1.0}}, "env.faults.downtime_fraction: must be in [0, 1)"),
        ({"decision": {"n_candidates": 0}}, "env.decision.n_candidates: must be >= 1"),
        ({"decision": {"offer": "best"}}, "env.decision.offer: 'best' not allowed (allowed: eta, priority, mixed)"),
        ({"robot": {"speed": 2.0}}, "env.robot.speed: unknown field"),
        ({"robot": {"max_speed": "fast"}}, "env.robot.max_speed: must be float"),
        ({"n_robots": 2.5}, "env.n_robots: must be int"),
        ({"faults": 0.3}, "env.faults: must be a mapping"),
        ({"episode": {"time_limit": -5.0}}, "env.episode.time_limit: must be > 0 or null"),
    ],
)
def test_bad_values(overrides, message):
    with pytest.raises(ConfigError) as err:
        load_scenario("site_small", **overrides)
    assert message in str(err.value)


def test_unknown_scenario():
    with pytest.raises(ConfigError, match=r"env: scenario 'moon' unknown \(allowed: site10x100"):
        load_scenario("moon")


def test_physical_consistency_errors():
    with pytest.raises(ConfigError, match="env.robot.reach"):
        Site(load_scenario("site10x100", robot={"reach": 0.5}))
    with pytest.raises(ConfigError, match="env.site.size"):
        Site(load_scenario("site10x100", site={"size": 5.0}))
    with pytest.raises(ConfigError, match="env.site.charge_power"):
        Site(load_scenario("site_small", site={"charge_power": 1.0}))
    with pytest.raises(ConfigError, match="env.obs"):
        from arl.envs.core import EnvCore

        EnvCore(load_scenario("site_small", obs={"use_local": False, "use_task": False, "use_global": False}))


def test_reward_weights_are_not_a_scenario_setting():
    # rewards come from reward=NAME (configs/reward/) alone: a scenario reward section would do nothing
    with pytest.raises(ConfigError, match=r"env.reward: unknown field \(allowed: name, structure, n_robots"):
        load_scenario("site_small", reward={"lam": 1.0})
