"""Scalability (issue 11 §3): a suite benchmark over a grid of team sizes × structure sizes
(``configs/suite/scalability.yaml``) read back as curves against the team size, one per structure
size: normalized censored TCT, EC, SR and the wall time of one decision of each method (to see
whether a central planner's solve grows with robots × tasks while a decentralized policy's does not).

    python -m arl.scalability results/scalability/DIR   # after arl benchmark suite=scalability ... output=DIR
    python -m arl.scalability DIR MORE... --output OUT  # DIR's methods with those of MORE merged in (later wins)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Sequence

from .envs.site import Site
from .evaluation import write_csv
from .plots import scale_curves
from .suite import load_suite

COLUMNS = (("tct_norm", "tct_censored_normalized_mean", "norm. TCT", 1.0), ("ec_kj", "ec_mean", "EC (kJ)", 1e-3),
           ("sr", "sr", "SR (%)", 1.0), ("decision_ms", "decision_ms_mean", "decision (ms)", 1.0))


def scalability_rows(folder: Path) -> list[dict]:
    """One row per scenario and method of a suite benchmark's folder, with the scenario's team size
    and block count (from the suite the folder names)."""
    info = json.loads((folder / "suite.json").read_text())
    rows = []
    for scenario in load_suite(info["suite"]).scenarios:
        path = folder / scenario.name / "metrics.json"
        if not path.exists():
            continue
        robots, blocks = scenario.site.n_robots, Site(scenario.site).structure.n_blocks
        if any(r["robots"] == robots and r["blocks"] == blocks for r in rows):
            raise ValueError(f"suite {info['suite']}: two scenarios have {robots} robots and {blocks} blocks (not a grid)")
        for m in json.loads(path.read_text())["methods"]:
            rows.append({"scenario": scenario.name, "robots": robots, "blocks": blocks, "method": m["method"],
                         **{col: scale * m[key] for col, key, _, scale in COLUMNS}})
    return rows


def scalability_table(rows: list[dict]) -> str:
    """Markdown: per block count, a table of each method's normalized TCT and decision time per team size."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    value = {(r["blocks"], r["robots"], r["method"]): r for r in rows}
    lines = ["Per cell: normalized censored TCT / wall time of one decision (ms); — where the method did not play."]
    for blocks in sorted({r["blocks"] for r in rows}):
        lines += ["", f"### {blocks} blocks", "", "| robots | " + " | ".join(methods) + " |", "|---|" + "---|" * len(methods)]
        for robots in sorted({r["robots"] for r in rows if r["blocks"] == blocks}):
            cells = [f"{value[blocks, robots, m]['tct_norm']:.3f} / {value[blocks, robots, m]['decision_ms']:.2f}"
                     if (blocks, robots, m) in value else "—" for m in methods]
            lines.append(f"| {robots} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def merged_rows(folders: Sequence[Path]) -> list[dict]:
    """The rows of several benchmarks of one suite: a method that a later folder holds for a
    scenario replaces the same method's row of an earlier folder (a re-measured method, or a
    learner that plays only some scenarios added to a run of the others)."""
    suites = {json.loads((f / "suite.json").read_text())["suite"] for f in folders}
    if len(suites) > 1:
        raise ValueError(f"folders of different suites ({', '.join(sorted(suites))}): combine runs of one suite")
    merged: dict[tuple[str, str], dict] = {}
    for folder in folders:
        merged.update({(r["scenario"], r["method"]): r for r in scalability_rows(folder)})
    return list(merged.values())


def write_scalability(folder: Path, more: Sequence[Path] = (), output: Path | None = None) -> str:
    """``scalability.csv``, ``scalability.md`` and ``scalability.png`` of ``folder``'s benchmark
    (with the methods of the ``more`` folders merged in, see :func:`merged_rows`), written to
    ``output`` (default: ``folder``); returns the markdown."""
    rows = merged_rows([folder, *more])
    title = "scalability: " + " + ".join(f.name for f in (folder, *more))
    folder = folder if output is None else output
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(folder / "scalability.csv", rows)
    text = scalability_table(rows)
    (folder / "scalability.md").write_text(text + "\n")
    scale_curves(rows, [(col, label) for col, _, label, _ in COLUMNS], folder / "scalability.png",
                 title=title)
    return text


def main(argv: Sequence[str] | None = None) -> None:
    """Command line: the folders of one suite's benchmarks, and where to write."""
    parser = argparse.ArgumentParser(description="scalability tables and curves of scalability-suite benchmarks")
    parser.add_argument("folders", nargs="+", type=Path, help="arl benchmark output folders of one suite (later ones win)")
    parser.add_argument("--output", type=Path, default=None, help="where to write (default: the first folder)")
    args = parser.parse_args(argv)
    print(write_scalability(args.folders[0], args.folders[1:], args.output))


if __name__ == "__main__":
    main()
