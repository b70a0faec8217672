"""The one numba configuration of the simulation's compiled kernels, and the vector length they share.

Kernels are compiled on first use and cached (``cache=True``: next to the sources, or numba's
fallback under ``$XDG_CACHE_HOME`` / ``~/.cache`` when they are read-only), so only the first run
on a machine pays the compilation (a few seconds). Where no cache location is writable at all, the
kernels are compiled on every run instead of failing at import.
"""

from __future__ import annotations

import math
from typing import Callable

import numba
from numba.core import types
from numba.extending import intrinsic

_CACHED = numba.njit(cache=True, nogil=True)
_UNCACHED = numba.njit(nogil=True)


def njit(fn: Callable) -> Callable:
    """Compile ``fn`` with the project's numba settings, cached where a cache can be written."""
    try:
        return _CACHED(fn)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return _UNCACHED(fn)


@intrinsic
def fma(typingctx, a, b, c):  # noqa: ARG001 (numba's intrinsic signature)
    """``a * b + c`` with one rounding (LLVM's ``llvm.fma``)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        return builder.fma(*args)

    return sig, codegen


@njit
def length(dx: float, dy: float) -> float:
    """Length of the vector (dx, dy) computed as numpy's ``np.linalg.norm`` of a 2-vector computes
    it (its dot product fuses ``dy * dy`` onto ``dx * dx``), so compiled and numpy geometry agree."""
    return math.sqrt(fma(dy, dy, dx * dx))
