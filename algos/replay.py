"""Replay storage whose checkpoints hold only the transitions it has.

torchrl's ``LazyTensorStorage`` allocates its full capacity at the first write, and its
``state_dict`` returns all of it, filled or not: a run's first checkpoints then write the whole
capacity (about 650 MB for ``site10x100`` at the default 50,000 transitions) however few
transitions were collected, and the write of ``last.pt`` at the end of a short run took as long as
a fifth of its collection. :class:`CompactTensorStorage` saves only the filled rows and restores
them into a storage of full capacity, so what a resumed run samples and overwrites is unchanged.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import is_tensor_collection
from torchrl.data import LazyTensorStorage


class CompactTensorStorage(LazyTensorStorage):
    """A ``LazyTensorStorage`` (of TensorDicts) whose state holds only its filled rows."""

    def state_dict(self) -> dict[str, Any]:
        state = super().state_dict()
        if is_tensor_collection(self._storage):
            state["_storage"] = self._storage[: len(self)].clone().state_dict()  # a view would save all rows
        return state

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        """Load a state of this class or of a plain ``LazyTensorStorage`` (all rows)."""
        self._storage = None  # rebuilt from the state, whatever its number of rows
        super().load_state_dict(state_dict)
        rows = self._storage
        if is_tensor_collection(rows) and rows.shape[0] < self.max_size:
            full = torch.empty_like(rows[:1].expand(self.max_size, *rows.shape[1:]))
            full[: rows.shape[0]] = rows
            self._storage = full
