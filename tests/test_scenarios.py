"""Scenario distributions and the env that draws a scenario at every reset (issue 10 §5)."""

import numpy as np
import pytest
import torch

from arl.envs.config import ConfigError, load_scenario
from arl.envs.core import BatchCore, MixtureCore
from arl.envs.generators import parse_spec
from arl.envs.scenarios import TRAIN_SEEDS, distribution_from_dict, load_scenario_distribution
from arl.envs.torchrl_env import ConstructionTorchEnv

OBS = {"use_classes": True, "use_deliveries": True}
LIKE = load_scenario("site10x100", obs=OBS, decision={"n_candidates": 6})


def test_draws_are_valid_varied_reproducible_and_keep_to_the_training_seeds():
    dist = load_scenario_distribution("generalist")
    draws = [dist.sample(np.random.default_rng(i), like=LIKE) for i in range(40)]
    again = [dist.sample(np.random.default_rng(i), like=LIKE) for i in range(40)]
    assert [d.structure for d in draws] == [d.structure for d in again]
    assert len({d.structure.split("/")[0] for d in draws}) >= 5  # structure families
    assert {d.site.depot_supply for d in draws} == {"all", "nearest", "typed"}
    assert {d.site.n_depots for d in draws} == {2, 3, 4}
    assert any(d.fleet.n_heavy for d in draws) and any(d.deliveries.initial < 1 for d in draws)
    for d in draws:
        seed = parse_spec(d.structure)[1]["seed"]
        assert TRAIN_SEEDS[0] <= seed < TRAIN_SEEDS[1] and TRAIN_SEEDS[0] <= d.deliveries.seed
        assert d.n_robots == 10 and d.obs.use_classes and d.obs.use_deliveries and d.decision.n_candidates == 6
        BatchCore(d)  # lays out: every drawn structure is buildable there


def test_a_restricted_distribution_draws_only_its_variants_and_refuses_bad_indices():
    dist = load_scenario_distribution("generalist")
    heavy = [i for i, v in enumerate(dist.variants) if v.get("fleet", {}).get("n_heavy")]
    only = dist.restricted(heavy)
    draws = [only.sample(np.random.default_rng(i), like=LIKE) for i in range(12)]
    assert len(heavy) >= 2 and all(d.fleet.n_heavy > 0 for d in draws)
    assert {d.fleet.n_heavy for d in draws} == {dist.variants[i]["fleet"]["n_heavy"] for i in heavy}
    assert only.choose == dist.choose and only.team_sizes == dist.team_sizes
    for bad in ([], [len(dist.variants)], [-1], [heavy[0], heavy[0]]):
        with pytest.raises(ConfigError, match=f"variants: distinct indices into the {len(dist.variants)} variants"):
            dist.restricted(bad)


def test_bad_distributions_name_the_field():
    base = {"name": "x", "env": "site10x100", "structures": "train"}
    with pytest.raises(ConfigError, match=r"variants\[0\].obs: not allowed"):
        distribution_from_dict({**base, "variants": [{"obs": {"use_local": False}}]}, "d")
    with pytest.raises(ConfigError, match="choose.decision.n_candidates: not allowed"):
        distribution_from_dict({**base, "choose": {"decision.n_candidates": [4, 8]}}, "d")
    with pytest.raises(ConfigError, match=r"variants\[0\] with site.n_depots=0"):
        distribution_from_dict({**base, "choose": {"site.n_depots": [2, 0]}}, "d")
    with pytest.raises(ConfigError, match="must be a mapping with 'name', 'env', 'structures'"):
        distribution_from_dict({"name": "x"}, "d")
    with pytest.raises(ConfigError, match="train.scenarios: 'nope' not found"):
        load_scenario_distribution("nope")
    assert distribution_from_dict({**base, "choose": {"n_robots": [10, 12]}}, "d").team_sizes == {10, 12}
    assert not distribution_from_dict(base, "d").heavy_fleets
    assert distribution_from_dict({**base, "choose": {"fleet.n_heavy": [0, 2]}}, "d").heavy_fleets
    assert distribution_from_dict({**base, "choose": {"fleet.n_heavy": [0, 2]}}, "d").slow_heavy
    fast = distribution_from_dict({**base, "choose": {"fleet.n_heavy": [0, 2], "fleet.heavy_speed": [1.0, 1.5]}}, "d")
    assert fast.heavy_fleets and not fast.slow_heavy  # one draw's heavy carriers are as fast as its standard robots


def test_a_distribution_extends_another_and_gives_what_differs(tmp_path):
    teams = load_scenario_distribution("generalist_teams")
    base = load_scenario_distribution("generalist")
    assert teams.team_sizes == {5, 10, 20} and teams.variants == base.variants
    assert teams.choose == {**base.choose, "n_robots": (5, 10, 20)}
    loop = tmp_path / "loop.yaml"
    loop.write_text(f"name: loop\nextends: {loop}\n")
    with pytest.raises(ConfigError, match="a cycle"):
        load_scenario_distribution(loop)
    (tmp_path / "bad.yaml").write_text("name: bad\nextends: nope\n")
    with pytest.raises(ConfigError, match="train.scenarios: 'nope' not found"):
        load_scenario_distribution(tmp_path / "bad.yaml")


def test_a_distribution_of_several_team_sizes_pads_to_the_largest_with_absent_slots_marked():
    from arl.envs.observation import OWN_FEATURES

    cfg = load_scenario("site10x100", obs=OBS)
    dist = load_scenario_distribution("generalist_teams")
    core = MixtureCore(cfg, dist, n_sites=4)
    assert core.padded and core.n_robots == 20
    seeds = [s for s in range(200) if dist.sample(np.random.default_rng(s), like=cfg).n_robots == 5][:2] + \
            [s for s in range(200) if dist.sample(np.random.default_rng(s), like=cfg).n_robots == 20][:2]
    tr = core.reset(range(4), seeds)
    cont = core._cores[0].store.scenario.actions.cont
    rng = np.random.default_rng(0)
    for _ in range(20):
        assert tr.present.tolist() == [[i < m for i in range(20)] for m in (5, 5, 20, 20)]
        absent = ~tr.present
        assert not tr.observation[absent].any() and not any(v[absent].any() for v in tr.events.values())
        assert (tr.action_mask[absent] == (np.arange(core.n_actions) == cont)).all()
        assert not tr.state[:2, OWN_FEATURES * 5: OWN_FEATURES * 20].any()
        ref = core._cores[0].obs.state([0])  # the 5-robot site's own state: its robots, then the site
        assert np.array_equal(tr.state[0, :OWN_FEATURES * 5], ref[0, :OWN_FEATURES * 5])
        assert np.array_equal(tr.state[0, OWN_FEATURES * 20:], ref[0, OWN_FEATURES * 5:])
        acts = np.where(tr.action_mask, rng.random(tr.action_mask.shape), -1).argmax(-1)
        acts[absent] = 0  # whatever an absent slot is given is dropped
        tr = core.step(range(4), acts)
    assert not MixtureCore(cfg, load_scenario_distribution("generalist"), n_sites=1).padded


def test_padded_torchrl_env_reports_present_and_passes_check_env_specs():
    from torchrl.envs.utils import check_env_specs

    from arl.envs.keys import AGENT_PRESENT

    dist = load_scenario_distribution("generalist_teams")
    for batch in ((), (3,)):
        env = ConstructionTorchEnv(load_scenario("site10x100", obs=OBS), batch_size=batch, scenarios=dist)
        check_env_specs(env)
    env.set_seed(5)
    td = env.rollout(30, break_when_any_done=False)
    present = td.get(AGENT_PRESENT)[..., 0]
    assert present.shape == (3, 30, 20)
    assert (present.sum(-1) == torch.tensor([s.cfg.n_robots for s in env.sites])[:, None]).all()
    assert AGENT_PRESENT not in ConstructionTorchEnv(load_scenario("site10x100"), batch_size=(2,)).reset().keys(True)


def test_mixture_core_draws_each_sites_scenario_from_its_episode_seed():
    cfg = load_scenario("site10x100", obs=OBS)
    dist = load_scenario_distribution("generalist")
    core = MixtureCore(cfg, dist, n_sites=3)
    tr = core.reset([0, 1, 2], [11, 12, 13])
    assert tr.observation.shape == (3, 10, core.obs_size) and tr.state.shape == (3, core.state_size)
    names = [s.structure.name for s in core.sites]
    assert len(set(names)) == 3
    one = BatchCore(dist.sample(np.random.default_rng(12), like=cfg))
    ref = one.reset([0], [12])
    assert core.sites[1].structure.name == one.sites[0].structure.name
    assert np.array_equal(tr.observation[1], ref.observation[0]) and np.array_equal(tr.action_mask[1], ref.action_mask[0])
    rng = np.random.default_rng(0)
    for _ in range(5):
        acts = np.where(tr.action_mask, rng.random(tr.action_mask.shape), -1).argmax(-1)
        tr = core.step([0, 1, 2], acts)
        ref = one.step([0], acts[1:2])
        assert np.array_equal(tr.observation[1], ref.observation[0])
    core.reset([1], [99])
    assert core.sites[1].structure.name != names[1] and core.sites[0].structure.name == names[0]


def test_torchrl_env_over_a_distribution_passes_check_env_specs_and_resets_into_new_scenarios():
    from torchrl.envs.utils import check_env_specs

    env = ConstructionTorchEnv(load_scenario("site10x100", obs=OBS), batch_size=(2,),
                               scenarios=load_scenario_distribution("generalist"))
    check_env_specs(env)
    env.set_seed(3)
    env.reset()
    first = [s.structure.name for s in env.sites]
    env.reset()
    assert [s.structure.name for s in env.sites] != first
    env.set_seed(3)
    env.reset()
    assert [s.structure.name for s in env.sites] == first
    td = env.rand_action(env.reset())
    assert env.step(td)["next", "agents", "observation"].dtype == torch.float32


def test_training_over_a_distribution_selects_on_validation_scenarios_and_evaluates_anywhere(tmp_path):
    from arl.cli import main

    run = tmp_path / "run"
    assert main(["train", "algo=iql", "env=site10x100", "train.scenarios=generalist", "env.obs.use_classes=true",
                 "env.obs.use_deliveries=true", "train.n_envs=2", "train.steps_per_env=8", "train.iterations=2",
                 "train.eval_every=2", "train.eval_episodes=1", "train.eval_scenarios=2", "train.progress=false",
                 "logger.wandb.mode=disabled", f"output={run}"]) == 0
    score = np.loadtxt(run / "logs" / "scalars" / "eval" / "tct_censored_normalized.csv", delimiter=",", ndmin=2)
    assert np.isfinite(score[:, 1]).all() and (score[:, 1] >= 1.0).all()
    out = tmp_path / "eval"  # the checkpoint's observation settings apply without being given again
    assert main(["benchmark", "algos=[iql]", "env=site10x100", "structure=pyramid7", f"checkpoint={run}/checkpoints/best.pt",
                 "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    assert (out / "metrics.json").exists()


def test_training_over_several_team_sizes_takes_a_shared_network_which_then_plays_any_team(tmp_path, capsys):
    from arl.cli import main

    args = ["env=site10x100", "train.scenarios=generalist_teams", "train.n_envs=2", "train.steps_per_env=8",
            "train.iterations=2", "train.eval_every=2", "train.eval_episodes=1", "train.eval_scenarios=2",
            "train.progress=false", "logger.wandb.mode=disabled"]
    refused = tmp_path / "refused"
    with pytest.raises(SystemExit) as stop:
        main(["train", "algo=iql", *args, f"output={refused}"])
    assert stop.value.code == 2 and not refused.exists()
    assert "only a learner with one shared network" in capsys.readouterr().err
    run = tmp_path / "run"
    assert main(["train", "algo=iql_shared", "algo.discounting=time", *args, f"output={run}"]) == 0
    for n in (5, 50):
        out = tmp_path / f"eval{n}"
        assert main(["benchmark", "algos=[iql_shared]", "env=site10x100", f"env.n_robots={n}", f"checkpoint={run}/checkpoints/best.pt",
                     "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
        assert (out / "metrics.json").exists()


def test_the_fault_trained_generalist_draws_every_fault_level_around_the_generalist():
    faults = load_scenario_distribution("generalist_faults")
    base = load_scenario_distribution("generalist")
    assert faults.variants == base.variants and faults.team_sizes == base.team_sizes
    cfg = load_scenario("site10x100")
    drawn = [faults.sample(np.random.default_rng(s), like=cfg).faults for s in range(100)]
    assert {f.downtime_fraction for f in drawn} == {0.0, 0.1, 0.2, 0.3}
    assert {f.comm_dropout for f in drawn} == {0.0, 0.1, 0.25} and {f.permanent_fraction for f in drawn} == {0.0, 0.1}
    assert all(base.sample(np.random.default_rng(s), like=cfg).faults.downtime_fraction == 0 for s in range(20))


def test_evaluations_on_a_selection_suite_play_its_scenarios_and_refuse_any_other_split(tmp_path):
    from arl.cli import main
    from arl.envs.scenarios import load_scenario_distribution
    from arl.train import TrainConfig, validation_sites

    site = load_scenario("site10x100", obs={"use_classes": True}, decision={"n_candidates": 16})
    dist = load_scenario_distribution("generalist")
    cfg = TrainConfig(scenarios="generalist", eval_suite="selection")
    own = validation_sites(site, "iql", cfg, dist, shared=False)
    every = validation_sites(site, "iql_shared", cfg, dist, shared=True)
    assert len(own) == 18 and len(every) == 19  # independent networks leave out the 20-robot twin
    assert all(s.obs == site.obs and s.decision == site.decision for s in every)  # what sizes the networks is the run's
    assert {s.n_robots for s in own} == {10} and {s.n_robots for s in every} == {10, 20}
    for name, split in (("allocation", "test"), ("validation", "validation")):
        with pytest.raises(ConfigError, match=f"train.eval_suite: {name} has split: {split} "
                                              r"\(allowed: a suite with split: selection, e.g. selection\)"):
            validation_sites(site, "iql", TrainConfig(eval_suite=name), None, shared=True)
    with pytest.raises(ConfigError, match="train.eval_suite: suite: 'nope' unknown"):
        validation_sites(site, "iql", TrainConfig(eval_suite="nope"), None, shared=True)
    with pytest.raises(ConfigError, match=r"its team sizes: 10, 20; independent networks play only their own"):
        validation_sites(load_scenario("site10x100", n_robots=5), "iql", cfg, None, shared=False)
    suite = tmp_path / "v.yaml"
    suite.write_text("name: v\nsplit: selection\nscenarios:\n  a: {env: site_small}\n"
                     "  b: {env: site_small, site: {depot_supply: nearest}}\n")
    run = tmp_path / "run"
    assert main(["train", "algo=iql", "env=site_small", "train.n_envs=2", "train.steps_per_env=8", "train.iterations=2",
                 "train.eval_every=2", "train.eval_episodes=1", f"train.eval_suite={suite}", "train.progress=false",
                 "logger.wandb.mode=disabled", f"output={run}"]) == 0
    score = np.loadtxt(run / "logs" / "scalars" / "eval" / "tct_censored_normalized.csv", delimiter=",", ndmin=2)
    assert np.isfinite(score[:, 1]).all() and (score[:, 1] >= 1.0).all() and (run / "checkpoints" / "best.pt").exists()


def test_a_suite_split_is_test_validation_or_selection(tmp_path):
    from arl.suite import load_suite

    assert load_suite("allocation").split == "test" and load_suite("validation").split == "validation"
    assert load_suite("selection").split == "selection"
    bad = tmp_path / "s.yaml"
    bad.write_text("name: s\nsplit: train\nscenarios:\n  a: {env: site_small}\n")
    with pytest.raises(ConfigError, match="split must be one of test, validation, selection, got 'train'"):
        load_suite(bad)
