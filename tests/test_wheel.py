"""The built wheel is complete: installed into an empty folder, away from the source tree, it runs
``arl evaluate`` with every ``arl`` module and config coming from that folder, even read-only."""

import ast
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOT_SHIPPED = (".git", ".venv", "build", "dist", "outputs", "results", "notebooks", "tests", "benchmarks", "wandb",
               "__pycache__", "*.egg-info", ".pytest_cache", ".hypothesis")
# Runs `python -m arl ARGS...` and then reports the file of every loaded arl module.
PROBE = """
import atexit, json, runpy, sys
atexit.register(lambda: print("MODULES " + json.dumps(
    {name: getattr(m, "__file__", None) for name, m in list(sys.modules.items()) if name.split(".")[0] == "arl"})))
sys.argv = ["arl", *sys.argv[1:]]
runpy.run_module("arl", run_name="__main__", alter_sys=True)
"""


def package_dirs() -> dict[str, str]:
    """setup.py's ``PACKAGE_DIRS``: import package -> folder."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    (node,) = [n for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "PACKAGE_DIRS"]
    return ast.literal_eval(node.value)


def shipped_files() -> set[str]:
    """What the wheel must hold: every module and YAML under the folders mapped to ``arl.*``."""
    out = set()
    for package, folder in package_dirs().items():
        base = ROOT / folder
        for path in [*base.rglob("*.py"), *base.rglob("*.yaml")]:
            if "__pycache__" not in path.parts:
                out.add("/".join([*package.split("."), *path.relative_to(base).parts]))
    return out


def read_only(target: Path, command: list[str]) -> tuple[list[str], bool]:
    """``command`` run with ``target`` read-only, and whether that could be arranged: by file
    permissions, or for root (which ignores them) by a read-only bind mount in a private mount
    namespace where the system allows one."""
    for path in [target, *target.rglob("*")]:
        path.chmod(path.stat().st_mode & ~0o222)
    if os.geteuid() != 0:
        return command, True
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode != 0:
        return command, False
    script = 'mount --bind "$0" "$0" && mount -o remount,bind,ro "$0" && exec "$@"'
    return ["unshare", "-m", "sh", "-c", script, str(target), *command], True


@pytest.mark.wheel
def test_installed_wheel_runs_without_the_source_tree(tmp_path):
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(*NOT_SHIPPED))
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    res = subprocess.run([*pip, "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp_path / "dist"), "."],
                         cwd=src, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    (wheel,) = (tmp_path / "dist").glob("arl_dta-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = shipped_files() - names
    assert not missing, f"left out of the wheel: {sorted(missing)}"
    assert all(n.startswith(("arl/", "arl_dta-")) for n in names), "only arl (and its metadata) may be installed"

    target = tmp_path / "target"
    res = subprocess.run([*pip, "install", "--no-deps", "--target", str(target), str(wheel)], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    work, out, cache = tmp_path / "work", tmp_path / "out", tmp_path / "cache"
    work.mkdir()
    args = ["evaluate", "algo=ptq", "env=site_small", "eval.episodes=1", "eval.progress=false", f"output={out}"]
    command, is_read_only = read_only(target, [sys.executable, "-c", PROBE, *args])
    env = {**os.environ, "PYTHONPATH": str(target), "XDG_CACHE_HOME": str(cache), "WANDB_MODE": "disabled"}
    try:
        res = subprocess.run(command, cwd=work, env=env, capture_output=True, text=True, timeout=120)
    finally:
        for path in [target, *target.rglob("*")]:
            path.chmod(path.stat().st_mode | 0o200)
    assert res.returncode == 0, res.stderr[-3000:]
    assert json.loads((out / "metrics.json").read_text())["methods"][0]["method"] == "ptq"
    modules = json.loads(next(line for line in res.stdout.splitlines() if line.startswith("MODULES "))[len("MODULES "):])
    assert {"arl.cli", "arl.configs", "arl.envs.site", "arl.algos.baselines.ptq"} <= modules.keys()
    outside = {name: file for name, file in modules.items() if file is None or not Path(file).is_relative_to(target)}
    assert not outside, f"arl modules loaded from outside the installed wheel: {outside}"
    if is_read_only:  # numba could not cache next to the sources and fell back to the user's cache
        assert not list(target.rglob("*.nbi")) and list(cache.rglob("*.nbi"))
