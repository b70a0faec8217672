"""The value learners' options: the semi-MDP discount, the loss over present robots of a padded env
(several team sizes), and the shared network on any team."""

import dataclasses

import pytest
import torch

from arl.algos.classes import ByClass
from arl.algos.iql import ACTION_VALUE, IQL, SharedNet, build_qnet
from arl.algos.learned import LearnedPolicy
from arl.algos.learner import EnvDims
from arl.algos.qmix import Mixer
from arl.cli import main, validate_command_line
from arl.envs.codes import Event
from arl.envs.config import ConfigError, load_scenario
from arl.envs.core import BatchCore, MixtureCore
from arl.envs.keys import AGENT_ACTION_MASK, AGENT_OBSERVATION, AGENT_PRESENT, AGENT_REWARD, AGENT_TERMINATED, event_key
from arl.envs.scenarios import load_scenario_distribution
from arl.envs.torchrl_env import ConstructionTorchEnv
from arl.registry import algorithm_config
from arl.transforms import with_reward
from arl.envs.rewards import reward_config


HEAVY = load_scenario("site10x100", fleet={"n_heavy": 2}, obs={"use_classes": True})  # robots 8 and 9 are heavy carriers


def env_and_dims(scenarios=None, site=None, team=False):
    """Two sites with the hierarchical reward (and with ``team`` the root team reward), and their dims."""
    base = ConstructionTorchEnv(site or load_scenario("site10x100"), batch_size=(2,), scenarios=scenarios)
    env = with_reward(base, reward_config("hierarchical"), team)
    env.set_seed(1)
    return env, EnvDims.of(base.core, env.full_action_spec_unbatched)


def learner(name, dims, **params):
    cfg = algorithm_config(name, {"batch_size": 16, **params})
    return (Mixer if name in ("vdn", "qmix") else IQL)(cfg, dims)


def frames(env, algo, steps=24):
    """A flat batch of transitions collected with the learner's exploring (at first random, legal) policy."""
    return env.rollout(steps, algo.collect_policy, break_when_any_done=False).reshape(-1)


def test_time_discount_raises_gamma_to_each_steps_seconds():
    env, dims = env_and_dims()
    data = frames(env, learner("iql", dims))
    next_value = torch.rand(*data["next"].get(AGENT_REWARD).shape)
    reward, term = data["next"].get(AGENT_REWARD), data["next"].get(AGENT_TERMINATED)
    elapsed = data["next"].get(event_key(Event.ELAPSED))
    assert elapsed.std() > 0  # decision epochs of different lengths
    targets = {}
    for discount in ("epoch", "time"):
        algo = learner("iql", dims, gamma=0.9, discounting=discount)
        targets[discount] = algo.loss.value_estimator.value_estimate(data.clone(), next_value=next_value)
    alive = (~term).float()
    assert torch.allclose(targets["epoch"], reward + 0.9 * alive * next_value)
    assert torch.allclose(targets["time"], reward + 0.9 ** elapsed * alive * next_value)


def test_mixers_refuse_the_time_discount():
    _, dims = env_and_dims()
    with pytest.raises(ConfigError, match="algo.discounting: 'time' needs per-robot rewards"):
        learner("qmix", dims, discounting="time")


def test_padded_env_trains_only_a_shared_network_on_its_present_robots():
    env, dims = env_and_dims(load_scenario_distribution("generalist_teams"))
    assert dims.padded and dims.n_agents == 20
    for name in ("iql", "qmix"):
        with pytest.raises(ConfigError, match="train.scenarios: draws several team sizes"):
            learner(name, dims)
    algo = learner("iql_shared", dims)
    data = frames(env, algo)
    present = data.get(AGENT_PRESENT)[..., 0]
    assert not present.all() and present.any()
    torch.manual_seed(0)
    loss = algo.loss(data.clone())["loss"]
    assert torch.isfinite(loss)
    garbage = data.clone()
    garbage["next"].get(AGENT_REWARD)[~present] = 1e6  # absent slots do not count
    torch.manual_seed(0)
    assert torch.equal(algo.loss(garbage)["loss"], loss)
    garbage["next"].get(AGENT_REWARD)[present] += 1.0
    torch.manual_seed(0)
    assert not torch.equal(algo.loss(garbage)["loss"], loss)
    algo.observe(data)
    assert set(algo.update()) >= {"train/loss"}


@pytest.mark.parametrize("encoder", ["mlp", "slots", "attention"])
def test_shared_network_runs_on_any_team_with_the_same_values(encoder):
    dims = EnvDims(20, 7, 5, 3, slots=((0, 1), (2, 3)), context=(4, 5, 6))
    net = build_qnet(algorithm_config("iql_shared", {"encoder": encoder}), dims).module
    shared = SharedNet(net)
    x = torch.randn(3, 20, 7)
    assert torch.equal(shared(x), net(x))
    assert torch.allclose(shared(x[:, :5]), net(x)[:, :5], atol=1e-6)  # other shapes, other rounding
    with pytest.raises(ValueError, match="SharedNet: needs a shared"):
        SharedNet(build_qnet(algorithm_config("iql", {"encoder": encoder}), dims).module)


@pytest.mark.parametrize("attention", [False, True])
def test_slot_encoder_values_follow_their_slots_when_slots_are_permuted(attention):
    from arl.algos.encoders import SlotQNet

    torch.manual_seed(0)
    slots, context = ((0, 1, 2), (3, 4, 5), (6, 7, 8)), (9, 10)
    net = SlotQNet(slots, context, n_other=3, num_cells=16, depth=2, attention=attention)
    x = torch.randn(4, 11)
    perm = [2, 0, 1]
    y = x.clone()
    for j, p in enumerate(perm):  # slot j of y is slot perm[j] of x
        y[:, list(slots[j])] = x[:, list(slots[p])]
    qx, qy = net(x), net(y)
    assert qx.shape == (4, 6)
    assert torch.allclose(qy[:, :3], qx[:, perm], atol=1e-6)  # equivariant slot values
    assert torch.allclose(qy[:, 3:], qx[:, 3:], atol=1e-6)  # invariant other values
    assert not torch.allclose(net(x + 0.5 * (torch.arange(11) == 9)), qx)  # the context matters


def test_slot_attention_mixes_the_slots_and_the_robot_into_each_slot_and_is_residual():
    """Each slot's updated embedding depends on every other slot and on the robot's features (what
    the mean/max pooling alone cannot give a slot); with its two residual branches zeroed the
    attention network is exactly the deep set with the same weights."""
    from arl.algos.encoders import SlotAttention, SlotQNet

    torch.manual_seed(0)
    block = SlotAttention(8, 3, 4)
    slots, context = torch.randn(3, 8), torch.randn(3)
    d_slots, d_context = torch.autograd.functional.jacobian(block, (slots, context))  # (K, e, K, e), (K, e, C)
    assert all(d_slots[i, :, j].abs().sum() > 0 for i in range(3) for j in range(3) if i != j)
    assert all(d_context[i].abs().sum() > 0 for i in range(3))

    layout, ctx = ((0, 1), (2, 3), (4, 5)), (6, 7)
    attention = SlotQNet(layout, ctx, n_other=2, num_cells=16, depth=1, attention=True)
    deep_set = SlotQNet(layout, ctx, n_other=2, num_cells=16, depth=1)
    deep_set.load_state_dict({k: v for k, v in attention.state_dict().items() if not k.startswith("attention.")})
    x = torch.randn(5, 8)
    assert not torch.allclose(attention(x), deep_set(x))
    with torch.no_grad():
        for layer in (attention.attention.attention_out, attention.attention.feedforward[-1]):
            layer.weight.zero_()
            layer.bias.zero_()
    assert torch.equal(attention(x), deep_set(x))


def test_attention_needs_a_width_its_heads_divide():
    from arl.algos.encoders import SlotAttention

    with pytest.raises(ValueError, match="width 6 is not a multiple of heads 4"):
        SlotAttention(6, 2, 4)
    dims = EnvDims(2, 7, 5, 3, slots=((0, 1), (2, 3)), context=(4, 5, 6))
    with pytest.raises(ConfigError, match="algo.num_cells: 24 gives slot embeddings 6 wide"):
        build_qnet(algorithm_config("iql", {"encoder": "attention", "num_cells": 24}), dims)
    assert build_qnet(algorithm_config("iql", {"encoder": "attention", "num_cells": 32}), dims) is not None


@pytest.mark.parametrize("encoder", ["slots", "attention"])
def test_slot_encoder_trains_and_plays_from_its_checkpoint(tmp_path, encoder):
    from arl.cli import main

    run = tmp_path / "run"
    assert main(["train", "algo=iql", f"algo.encoder={encoder}", "env=site_small", "train.n_envs=2", "train.steps_per_env=8",
                 "train.iterations=2", "train.eval_every=2", "train.eval_episodes=1", "train.progress=false",
                 "logger.wandb.mode=disabled", f"output={run}"]) == 0
    out = tmp_path / "eval"
    assert main(["benchmark", "algos=[iql]", "env=site_small", f"checkpoint={run}/checkpoints/best.pt", "eval.episodes=1",
                 "eval.progress=false", f"output={out}"]) == 0
    env, dims = env_and_dims()
    assert dims.slots and len(dims.slots) == 8 and not set(sum(dims.slots, ())) & set(dims.context)
    assert sorted(sum(dims.slots, ()) + dims.context) == list(range(dims.n_obs))
    with pytest.raises(ConfigError, match="algo.encoder: 'slots' needs the task slots"):
        build_qnet(algorithm_config("iql", {"encoder": "slots"}), EnvDims(2, 5, 5, 3))


def test_a_learned_policy_acts_on_one_thread_and_leaves_the_callers_threads_as_they_were():
    from arl.algos.base import decision_context
    from arl.algos.learned import LearnedPolicy
    from arl.envs.core import EnvCore

    seen = []

    core = EnvCore(load_scenario("site_small"))
    ctx = decision_context(core.site, core.reset(0), False)

    class Probe(torch.nn.Module):
        def forward(self, obs):
            seen.append(torch.get_num_threads())
            return torch.zeros(obs.shape[0], ctx.action_mask.shape[1])

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        actions = LearnedPolicy(Probe()).act(ctx)
        assert ctx.action_mask[range(len(actions)), actions].all()  # the mask is applied
        assert seen == [1] and torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)


@pytest.mark.parametrize("name", ["iql", "iql_shared"])
@pytest.mark.parametrize("encoder", ["mlp", "slots"])
def test_class_networks_give_each_robot_its_own_class_values_and_gradients(name, encoder):
    """nets: class -- a heavy carrier's values come from the heavy set and a standard robot's (and
    an absent slot's, whose observation is zero) from the standard set, by the relative speed in
    the observation; a loss on one class's rows moves only that class's networks."""
    torch.manual_seed(0)
    dims = EnvDims(4, 7, 5, 3, slots=((0, 1), (2, 3)), context=(4, 5, 6), speed=4)
    net = build_qnet(algorithm_config(name, {"encoder": encoder, "nets": "class"}), dims).module
    assert isinstance(net, ByClass)
    x = torch.randn(3, 4, 7)
    x[..., 4] = torch.tensor([1.0, 1.0, 2 / 3, 1.0])  # robot 2 is a heavy carrier
    x[2, 3] = 0.0  # an absent slot of a padded env
    heavy = torch.tensor([False, False, True, False])
    out = net(x)
    assert torch.equal(out[:, ~heavy], net.standard(x)[:, ~heavy]) and torch.equal(out[:, heavy], net.heavy(x)[:, heavy])
    assert not torch.allclose(net.standard(x)[:, heavy], net.heavy(x)[:, heavy])
    for rows, moved, still in ((heavy, net.heavy, net.standard), (~heavy, net.standard, net.heavy)):
        net.zero_grad(set_to_none=True)
        net(x)[:, rows].sum().backward()
        assert all(p.grad is None or not p.grad.any() for p in still.parameters())
        assert any(p.grad is not None and p.grad.any() for p in moved.parameters())


@pytest.mark.parametrize("name", ["iql", "iql_shared", "vdn", "qmix"])
@pytest.mark.parametrize("encoder", ["mlp", "slots"])
def test_class_networks_collect_act_and_update_on_a_heavy_fleet(name, encoder):
    """The collection policy (each set stacked where it can be) and the acting network give the
    routed network's values on a fleet with heavy carriers; every value learner updates with them."""
    env, dims = env_and_dims(site=HEAVY, team=name in ("vdn", "qmix"))
    assert dims.speed is not None
    algo = learner(name, dims, encoder=encoder, nets="class")
    data = frames(env, algo, steps=8)
    obs = data[AGENT_OBSERVATION]
    assert (obs[:, 8:, dims.speed] < 1).all() and (obs[:, :8, dims.speed] == 1).all()
    with torch.no_grad():
        values, heavy = algo.qnet.module(obs), algo.qnet.module.heavy(obs)
        legal = data[AGENT_ACTION_MASK]  # the collected values of illegal actions are masked out
        assert torch.allclose(data[ACTION_VALUE][legal], values[legal], atol=1e-5)
        assert torch.equal(values[:, 8:], heavy[:, 8:]) and not torch.allclose(values[:, :8], heavy[:, :8])
        assert torch.allclose(algo.actor()(obs), values, atol=1e-5)
    algo.observe(data)
    assert set(algo.update()) >= {"train/loss"}


def test_class_networks_read_the_speed_column_the_env_declares_and_need_slower_heavy_carriers():
    core = BatchCore(load_scenario("site_small", fleet={"n_heavy": 1}, obs={"use_classes": True}))
    obs = core.reset([0], [0]).observation[0]
    speed = EnvDims.of(core).speed
    assert obs[:-1, speed].tolist() == [1.0] * (core.n_robots - 1) and obs[-1, speed] < 1.0
    assert EnvDims.of(BatchCore(load_scenario("site_small"))).speed is None
    for heavy_speed in (1.5, 1.5 * (1 - 1e-7)):  # as fast, or too nearly as fast to tell apart
        as_fast = load_scenario("site_small", fleet={"n_heavy": 1, "heavy_speed": heavy_speed}, obs={"use_classes": True})
        assert EnvDims.of(BatchCore(as_fast)).speed is None
    generalist, classes = load_scenario_distribution("generalist"), load_scenario("site10x100", obs={"use_classes": True})
    assert EnvDims.of(MixtureCore(classes, generalist)).speed == EnvDims.of(BatchCore(classes)).speed is not None
    fast_base = load_scenario("site10x100", obs={"use_classes": True}, fleet={"n_heavy": 1, "heavy_speed": 2.0})
    assert EnvDims.of(MixtureCore(fast_base, generalist)).speed is not None  # the draws' fleets count, not the base's
    assert EnvDims.of(MixtureCore(classes, dataclasses.replace(generalist, slow_heavy=False))).speed is None
    with pytest.raises(ConfigError, match=r"algo.nets: 'class' tells .* needs env.obs.use_classes: true and heavy "
                                          r"carriers slower than the standard robots \(env.fleet.heavy_speed < 0.999 x "):
        build_qnet(algorithm_config("iql", {"nets": "class"}), EnvDims(2, 5, 5, 3))
    with pytest.raises(ConfigError, match=r"algo.nets: 'mixed' not allowed \(allowed: robot, class\)"):
        validate_command_line("train", ["algo=iql", "env=site_small", "algo.nets=mixed"], False)


def test_class_networks_train_with_heavy_carrier_demonstrations_and_play_from_their_checkpoint(tmp_path):
    run, env = tmp_path / "run", ["env=site_small", "env.obs.use_classes=true", "env.fleet.n_heavy=1"]
    assert main(["train", "algo=iql", "algo.encoder=slots", "algo.nets=class", "algo.demo_weight=1.0", *env,
                 "train.demonstrator=lookahead", "train.demo_robots=heavy", "train.n_envs=2", "train.steps_per_env=8",
                 "train.iterations=2", "train.eval_every=2", "train.eval_episodes=1", "train.progress=false",
                 "logger.wandb.mode=disabled", f"output={run}"]) == 0
    assert main(["benchmark", "algos=[iql]", *env, f"checkpoint={run}/checkpoints/best.pt", "eval.episodes=1",
                 "eval.progress=false", f"output={tmp_path / 'eval'}"]) == 0
    best, cfg = run / "checkpoints" / "best.pt", algorithm_config("iql", {})
    site = load_scenario("site_small", obs={"use_classes": True}, fleet={"n_heavy": 1})
    assert isinstance(LearnedPolicy.from_checkpoint(best, IQL, type(cfg), EnvDims.of(BatchCore(site))).net, ByClass)
    as_fast = load_scenario("site_small", obs={"use_classes": True}, fleet={"n_heavy": 1, "heavy_speed": 1.5})
    with pytest.raises(ConfigError, match=rf"checkpoint: {best} holds class networks \(algo.nets: class\)"):
        LearnedPolicy.from_checkpoint(best, IQL, type(cfg), EnvDims.of(BatchCore(as_fast)))
