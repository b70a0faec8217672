"""Scalability tables (arl/scalability.py) from real suite benchmarks: the scalability grid with
one method and one episode, and a suite that is not a grid."""

import pytest

from arl.cli import main
from arl.scalability import write_scalability


def test_rows_table_and_figure_of_the_scalability_grid(tmp_path):
    out = tmp_path / "grid"
    assert main(["benchmark", "suite=scalability", "algos=[greedy]", "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    text = write_scalability(out)
    assert {p.name for p in out.glob("scalability.*")} == {"scalability.csv", "scalability.md", "scalability.png"}
    lines = (out / "scalability.csv").read_text().splitlines()
    assert lines[0] == "scenario,robots,blocks,method,tct_norm,ec_kj,sr,decision_ms"
    assert len(lines) == 1 + 16
    assert all(f"### {b} blocks" in text for b in (50, 100, 300, 1000)) and "| 50 | " in text


def test_a_suite_that_is_not_a_grid_is_refused(tmp_path):
    out = tmp_path / "smoke"  # small and small_dynamic: both 3 robots on the same structure
    assert main(["benchmark", "suite=smoke", "algos=[ptq]", "eval.episodes=1", "eval.progress=false", f"output={out}"]) == 0
    with pytest.raises(ValueError, match="two scenarios have 3 robots"):
        write_scalability(out)
