import torch
from tensordict import TensorDict
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from arl.algos.replay import CompactTensorStorage


def _data(n, start=0):
    x = torch.arange(start, start + n, dtype=torch.float32)
    return TensorDict({"x": x[:, None].expand(n, 3).clone(), "nested": {"y": x.long()}}, batch_size=[n])


def _buffer(storage):
    return TensorDictReplayBuffer(storage=storage, batch_size=4)


def test_state_holds_only_the_filled_rows_and_restores_full_capacity():
    buf = _buffer(CompactTensorStorage(100))
    buf.extend(_data(10))
    state = buf.state_dict()
    saved = state["_storage"]["_storage"]["x"]
    assert saved.shape[0] == 10 and saved.untyped_storage().nbytes() == saved.numel() * saved.element_size()
    back = _buffer(CompactTensorStorage(100))
    back.load_state_dict(state)
    assert len(back) == 10 and torch.equal(back[:]["x"], buf[:]["x"])
    assert back._storage._storage.shape[0] == 100
    for b in (buf, back):  # both go on alike: the same writes land in the same rows
        b.extend(_data(95, start=10))
    assert torch.equal(back[:]["x"], buf[:]["x"]) and torch.equal(back[:]["nested", "y"], buf[:]["nested", "y"])


def test_loads_the_state_of_a_plain_lazy_storage():
    plain = _buffer(LazyTensorStorage(50))
    plain.extend(_data(20))
    back = _buffer(CompactTensorStorage(50))
    back.load_state_dict(plain.state_dict())
    assert len(back) == 20 and torch.equal(back[:]["x"], plain[:]["x"])
    back.extend(_data(40, start=20))
    plain.extend(_data(40, start=20))
    assert torch.equal(back[:]["x"], plain[:]["x"])
