"""Scalability tables (arl/scalability.py) from real suite benchmarks: the scalability grid with
one method and one episode, and a suite that is not a grid."""

import json
import shutil

import pytest

from arl.cli import main
from arl.scalability import main as scalability_main
from arl.scalability import merged_rows, write_scalability


def test_rows_table_and_figure_of_the_scalability_grid(tmp_path):
    out = tmp_path / "grid"
    assert main(["benchmark", "suite=scalability", "algos=[greedy]", "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    text = write_scalability(out)
    assert {p.name for p in out.glob("scalability.*")} == {"scalability.csv", "scalability.md", "scalability.png"}
    lines = (out / "scalability.csv").read_text().splitlines()
    assert lines[0] == "scenario,robots,blocks,method,tct_norm,ec_kj,sr,decision_ms"
    assert len(lines) == 1 + 16
    assert all(f"### {b} blocks" in text for b in (50, 100, 300, 1000)) and "| 50 | " in text
    later = tmp_path / "later"  # a re-measure of greedy on one scenario, with a learner that played only it
    (later / "r10_b50").mkdir(parents=True)
    shutil.copy(out / "suite.json", later)
    metrics = json.loads((out / "r10_b50" / "metrics.json").read_text())
    greedy = metrics["methods"][0]
    metrics["methods"] = [dict(greedy, tct_censored_normalized_mean=9.0), dict(greedy, method="iql")]
    (later / "r10_b50" / "metrics.json").write_text(json.dumps(metrics))
    rows = {(r["scenario"], r["method"]): r["tct_norm"] for r in merged_rows([out, later])}
    assert len(rows) == 17 and rows["r10_b50", "greedy"] == 9.0 and rows["r5_b50", "greedy"] != 9.0
    assert rows["r10_b50", "iql"] == greedy["tct_censored_normalized_mean"]
    scalability_main([str(out), str(later), "--output", str(tmp_path / "both")])
    assert "| 10 | 9.000 / " in (tmp_path / "both" / "scalability.md").read_text() and (tmp_path / "both" / "scalability.png").exists()
    (later / "suite.json").write_text(json.dumps({**json.loads((later / "suite.json").read_text()), "suite": "smoke"}))
    with pytest.raises(ValueError, match="different suites"):
        merged_rows([out, later])


def test_a_suite_that_is_not_a_grid_is_refused(tmp_path):
    out = tmp_path / "smoke"  # small and small_dynamic: both 3 robots on the same structure
    assert main(["benchmark", "suite=smoke", "algos=[ptq]", "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    with pytest.raises(ValueError, match="two scenarios have 3 robots"):
        write_scalability(out)

