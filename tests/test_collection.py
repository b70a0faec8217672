import numpy as np
import pytest
import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.data import Categorical
from torchrl.modules import EGreedyModule, MultiAgentMLP

from arl.algos.collection import EGreedy, ExploringQPolicy, StackedMLP, collection_policy, single_threaded, stackable
from arl.envs.config import load_scenario
from arl.registry import algorithm_config
from arl.train import Trainer, TrainConfig

PAPER = {"task_completion": {"tau": 1.0}, "time_efficiency": {"k": 0.01}, "collaboration": {"lam": 10.0}}


@pytest.mark.parametrize("lead", [(), (1,), (8,), (256,), (3, 5)])
@pytest.mark.parametrize("activation", [torch.nn.Tanh, torch.nn.ReLU])
def test_stacked_mlp_equals_vmap_bit_for_bit(lead, activation):
    torch.manual_seed(0)
    net = MultiAgentMLP(13, 5, 4, centralized=False, share_params=False, depth=2, num_cells=32, activation_class=activation)
    x = torch.randn(*lead, 4, 13)
    with torch.no_grad():
        assert torch.equal(StackedMLP(net)(x), net(x))


def test_only_unshared_decentralized_networks_are_stacked():
    assert stackable(MultiAgentMLP(5, 3, 4, centralized=False, share_params=False, depth=1, num_cells=8))
    assert not stackable(MultiAgentMLP(5, 3, 4, centralized=False, share_params=True, depth=1, num_cells=8))
    assert not stackable(MultiAgentMLP(5, 3, 4, centralized=True, share_params=False, depth=1, num_cells=8))
    with pytest.raises(ValueError, match="StackedMLP"):
        StackedMLP(MultiAgentMLP(5, 3, 4, centralized=False, share_params=True, depth=1, num_cells=8))


def _trainer(tmp_path, name):
    algo = algorithm_config(name, {"eps_frames": 500, "batch_size": 32, "updates_per_batch": 2, "num_cells": 32})
    train = TrainConfig(n_envs=3, steps_per_env=8, iterations=3, eval_every=10, eval_episodes=1, checkpoint_every=10, progress=False)
    return Trainer(load_scenario("site_small"), name, algo, PAPER, train, tmp_path, loggers=[])


@pytest.mark.parametrize("name", ["iql", "qmix"])
def test_training_equals_training_with_the_learners_own_policy(tmp_path, monkeypatch, name):
    """The collection policy changes nothing: the same losses, parameters and replay contents as
    collecting with the learner's own (vmap) policy through the same torchrl Collector."""
    fast = _trainer(tmp_path / "fast", name)
    fast.train()
    monkeypatch.setattr("arl.algos.iql.collection_policy", lambda policy: policy)
    plain = _trainer(tmp_path / "plain", name)
    plain.train()
    for key, value in plain.algo.loss.state_dict().items():
        assert torch.equal(value, fast.algo.loss.state_dict()[key]), key
    assert plain.algo.collect_policy is plain.algo.explore and fast.algo.collect_policy is not fast.algo.explore
    a, b = plain.algo.buffer[:], fast.algo.buffer[:]
    assert len(plain.algo.buffer) == len(fast.algo.buffer) == 72
    assert set(a.keys(True, True)) == set(b.keys(True, True))
    for key in a.keys(True, True):
        assert torch.equal(a.get(key), b.get(key)), key


def test_collection_policy_shares_the_parameters(tmp_path):
    t = _trainer(tmp_path, "iql")
    policy = collection_policy(t.algo.explore)
    td = t.env.reset()
    with torch.no_grad():
        for p in t.algo.qnet.parameters():
            p.add_(0.5)  # an optimizer step changes the live parameters in place
        ref = t.algo.policy(td.clone())
        out = policy(td.clone())
    value = ("agents", "action_value")
    assert torch.equal(ref.get(value), out.get(value))
    assert np.isfinite(out.get(value).numpy()).all()


@pytest.mark.parametrize("name", ["iql", "iql_shared"])
@pytest.mark.parametrize("mode", [ExplorationType.RANDOM, ExplorationType.DETERMINISTIC])
def test_exploring_policy_equals_the_learners_modules(tmp_path, name, mode):
    """Same outputs and the same random draws as Q-network -> QValueModule -> EGreedyModule."""
    t = _trainer(tmp_path, name)
    t.algo.exploration.eps.fill_(0.5)  # both greedy and random actions
    td = t.env.reset()
    outs = []
    for policy in (t.algo.explore, collection_policy(t.algo.explore)):
        torch.manual_seed(3)
        with torch.no_grad(), set_exploration_type(mode):
            outs.append(policy(td.clone()))
        outs.append(torch.rand(()))  # the RNG stream after the call
    ref, after_ref, out, after_out = outs
    assert isinstance(collection_policy(t.algo.explore), ExploringQPolicy)
    assert set(ref.keys(True, True)) == set(out.keys(True, True))
    for key in ref.keys(True, True):
        assert torch.equal(ref.get(key), out.get(key)), key
    assert torch.equal(after_ref, after_out)
    greedy = ref.get(("agents", "action_value")).argmax(-1)
    explored = (ref.get(("agents", "action")) != greedy).any()
    assert explored if mode is ExplorationType.RANDOM else not explored


def test_collection_policy_names_what_it_needs():
    net = TensorDictModule(torch.nn.Linear(3, 2), in_keys=["x"], out_keys=["y"])
    with pytest.raises(ValueError, match="collection_policy: needs Q-network"):
        collection_policy(TensorDictSequential(net))


def test_single_threaded_produces_each_item_on_one_thread():
    seen = []

    def items():
        for i in range(3):
            seen.append(torch.get_num_threads())
            yield i

    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        outside = []
        for item in single_threaded(items()):
            outside.append(torch.get_num_threads())
        assert seen == [1, 1, 1] and outside == [2, 2, 2] and item == 2
    finally:
        torch.set_num_threads(before)


@pytest.mark.parametrize("init,end,frames", [(1.0, 0.05, 20000), (0.7, 0.1, 333), (1.0, 0.05, 7), (0.3, 0.3, 10)])
def test_egreedy_anneals_exactly_like_torchrl(init, end, frames):
    """EGreedy.step(n) gives epsilon bit for bit as EGreedyModule's n single-frame steps, before,
    at and after the end of the annealing."""
    spec = Categorical(11, shape=(10,))
    ours = EGreedy(spec, eps_init=init, eps_end=end, annealing_num_steps=frames)
    theirs = EGreedyModule(spec, eps_init=init, eps_end=end, annealing_num_steps=frames)
    for n in (1, 1280, 1280, 5, 25000, 3):
        ours.step(n)
        theirs.step(n)
        assert torch.equal(ours.eps, theirs.eps)
    assert float(ours.eps) == pytest.approx(end)
