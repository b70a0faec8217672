import json
import subprocess
import sys


def arl(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "arl", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_run_writes_table_metrics_and_gif(tmp_path):
    out = tmp_path / "run"
    res = arl("run", "--env", "site_small", "--episodes", "2", "--output", str(out))
    assert res.returncode == 0, res.stderr
    assert "| random |" in res.stdout
    data = json.loads((out / "metrics.json").read_text())
    assert data["summary"]["episodes"] == 2 and len(data["episodes"]) == 2
    assert (out / "episode.gif").stat().st_size > 0


def test_run_refuses_to_overwrite(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("precious")
    res = arl("run", "--env", "site_small", "--episodes", "1", "--output", str(out))
    assert res.returncode != 0 and "--overwrite" in res.stderr
    assert (out / "keep.txt").read_text() == "precious"


def test_bad_scenario_is_one_clear_line(tmp_path):
    res = arl("render", "--env", "nowhere", "--output", str(tmp_path / "x.gif"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "env: scenario 'nowhere' unknown (allowed:" in lines[0]


def test_render(tmp_path):
    res = arl("render", "--env", "site_small", "--output", str(tmp_path / "ep.gif"))
    assert res.returncode == 0 and (tmp_path / "ep.gif").exists()
