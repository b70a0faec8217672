"""Table 1 over training seeds (arl/table1.py) on hand-made benchmark folders with known answers,
and its script."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from arl.stats import iqm, welch_test
from arl.table1 import gather, summarize, write_table1

ROOT = Path(__file__).resolve().parent.parent
FIELDS = ["method", "episode", "success", "tct", "time_limit", "lower_bound", "energy", "task_success"]


def _suite_folder(path: Path, tcts: dict[str, dict[str, list[float]]], limit: float = 300.0) -> Path:
    """A suite benchmark's folder: ``tcts[scenario][method]`` per-episode TCTs (NaN: failed)."""
    path.mkdir(parents=True)
    (path / "suite.json").write_text(json.dumps({"leverage": {s: {} for s in tcts}}))
    for scenario, methods in tcts.items():
        (path / scenario).mkdir()
        with open(path / scenario / "episodes.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(FIELDS)
            for method, values in methods.items():
                for i, t in enumerate(values):
                    ok = not np.isnan(t)
                    w.writerow([method, i, float(ok), t, limit, 100.0, 1000.0 * (t if ok else limit), 1.0])
    return path


def _study(tmp_path):
    # iql: seed 0 plays 110/120 and 210/220 s, seed 1 130/140 and 230/240 s; ptq 150/160, 250/260 s
    # (seed 0's folder) and planner, like ptq minus 10 s, fails its last episode on "b" (counted at 300 s)
    seed0 = _suite_folder(tmp_path / "s0", {"a": {"iql": [110, 120], "ptq": [150, 160], "planner": [140, 150]},
                                            "b": {"iql": [210, 220], "ptq": [250, 260], "planner": [240, np.nan]}})
    seed1 = _suite_folder(tmp_path / "s1", {"a": {"iql": [130, 140], "ptq": [999, 999]},
                                            "b": {"iql": [230, 240], "ptq": [999, 999]}})
    return {"iql": [seed0, seed1]}


def test_runs_seeds_and_welch_on_hand_made_folders(tmp_path):
    runs = gather(_study(tmp_path))
    assert [r.method for r in runs] == ["iql", "ptq", "planner"]
    ptq = runs[1]
    assert len(ptq.values) == 1 and list(ptq.values[0]["a"]["tct"]) == [150, 160]  # from the first folder only
    rows = {r["method"]: r for r in summarize(runs)}
    iql = rows["iql"]
    assert iql["seeds"] == 2 and iql["runs"] == 4
    # per-seed means over scenarios: (1.1+1.2+2.1+2.2)/4 = 1.65 and 1.85
    assert iql["mean"] == pytest.approx(1.75) and iql["std"] == pytest.approx(np.std([1.65, 1.85], ddof=1))
    assert iql["iqm"] == pytest.approx(iqm([1.1, 1.2, 1.3, 1.4, 2.1, 2.2, 2.3, 2.4]))
    assert rows["planner"]["mean"] == pytest.approx((1.4 + 1.5 + 2.4 + 3.0) / 4)  # the failure counts at 300 s
    assert rows["planner"]["sr"] == pytest.approx(75.0)
    # runs averaged over scenarios: iql 1.6, 1.7, 1.8, 1.9; ptq 2.0, 2.1; planner (the only classical) 1.9, 2.25
    assert iql["vs_ptq_diff"] == pytest.approx(1.75 - 2.05) and iql["vs_ptq_t"] < 0 and iql["vs_ptq_p"] < 0.05
    assert iql["vs_best_method"] == "planner" and iql["vs_best_diff"] == pytest.approx(1.75 - 2.075)
    assert iql["vs_best_p"] == pytest.approx(welch_test([1.6, 1.7, 1.8, 1.9], [1.9, 2.25])[1])


def test_write_and_the_script(tmp_path):
    learned = _study(tmp_path)
    text = write_table1(tmp_path / "out", learned, "hand-made")
    assert "| iql | 2 | 4 |" in text and "### a" in text and "- `iql`: against `ptq` difference" in text
    assert {p.name for p in (tmp_path / "out").iterdir()} == {"table1.md", "table1.csv", "table1.png"}
    res = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "table1.py"), "--learned", "iql",
                          *map(str, learned["iql"]), "--output", str(tmp_path / "cli")], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "cli" / "table1.md").read_text() == (tmp_path / "out" / "table1.md").read_text().replace("hand-made", "Table 1")


def test_a_folder_without_the_learned_method_is_refused(tmp_path):
    learned = _study(tmp_path)
    with pytest.raises(ValueError, match="vdn: not in the suite results"):
        gather({"vdn": learned["iql"][:1]})
    with pytest.raises(FileNotFoundError, match="no suite.json or episodes.csv"):
        gather({"iql": [tmp_path]})


def test_every_learned_method_is_tested(tmp_path):
    # vdn plays the same scenarios as iql, 20 s slower; both get their own Welch tests against PTQ and the planner
    folder = _suite_folder(tmp_path / "s0", {"a": {"iql": [110, 120], "vdn": [130, 140], "ptq": [150, 160], "planner": [140, 150]},
                                             "b": {"iql": [210, 220], "vdn": [230, 240], "ptq": [250, 260], "planner": [240, 250]}})
    rows = {r["method"]: r for r in summarize(gather({"iql": [folder], "vdn": [folder]}))}
    assert rows["vdn"]["vs_best_method"] == rows["iql"]["vs_best_method"] == "planner"
    assert rows["vdn"]["vs_ptq_diff"] == pytest.approx(rows["iql"]["vs_ptq_diff"] + 0.2)
    assert "vs_ptq_p" not in rows["ptq"] and "vs_ptq_p" not in rows["planner"]


def test_two_variants_of_one_method_side_by_side_under_their_labels(tmp_path):
    # a second run of iql, 10 s faster, in a folder of its own: shown as iql+x beside iql, PTQ and the planner from the first
    learned = _study(tmp_path)
    variant = _suite_folder(tmp_path / "v0", {"a": {"iql": [100, 110]}, "b": {"iql": [200, 210]}})
    runs = gather({"iql": learned["iql"], "iql+x=iql": [variant]})
    assert [r.method for r in runs] == ["iql", "iql+x", "ptq", "planner"]
    assert list(runs[1].values[0]["a"]["tct"]) == [100, 110] and len(runs[0].values) == 2
    rows = {r["method"]: r for r in summarize(runs)}
    assert rows["iql+x"]["mean"] == pytest.approx((1.0 + 1.1 + 2.0 + 2.1) / 4)
    with pytest.raises(ValueError, match="vdn: not in the suite results"):
        gather({"iql+x=vdn": [variant]})
