from arl.envs import jit


def test_kernels_compile_without_a_writable_cache(monkeypatch):
    def no_locator(fn):
        raise RuntimeError(f"cannot cache function {fn.__name__!r}: no locator available for file 'x.py'")

    monkeypatch.setattr(jit, "_CACHED", no_locator)

    @jit.njit
    def double(x: float) -> float:
        return 2.0 * x

    assert double(1.5) == 3.0
    assert jit.length(3.0, 4.0) == 5.0
