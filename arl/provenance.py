"""Where a job ran: the host and library versions, appended to ``machines.jsonl`` in every output
folder at every start (a resumed run adds a line). Runs are bit-exact only on one machine (README
"Determinism"), so a result that does not reproduce elsewhere can be traced to the host."""

from __future__ import annotations

import json
import platform
import time
from importlib import metadata
from pathlib import Path

PACKAGES = ("torch", "torchrl", "tensordict", "numpy", "numba", "scipy", "pymunk")
SIMD_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f")  # the vector units float results depend on
RECORD_FILE = "machines.jsonl"


def _cpu() -> tuple[str, list[str]]:
    """The CPU's model name and which of :data:`SIMD_FLAGS` it has (Linux; elsewhere the platform's
    processor string and no flags)."""
    try:
        info = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return platform.processor() or "unknown", []
    field = lambda key: next((ln.split(":", 1)[1].strip() for ln in info if ln.startswith(key)), "")  # noqa: E731
    flags = set(field("flags").split())
    return field("model name") or "unknown", [f for f in SIMD_FLAGS if f in flags]


def machine_record() -> dict:
    """This process's host: time (UTC), Python, platform, CPU model and vector units, and the
    versions of the numerical packages (None where one is not installed)."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    model, simd = _cpu()
    return {"time": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "python": platform.python_version(),
            "platform": platform.platform(), "cpu": model, "simd": simd, "packages": versions}


def record_machine(folder: Path) -> None:
    """Append this host's :func:`machine_record` to ``folder/machines.jsonl``."""
    with open(folder / RECORD_FILE, "a") as fh:
        fh.write(json.dumps(machine_record()) + "\n")
