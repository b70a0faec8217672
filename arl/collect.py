"""``arl collect DIR``: gather the results of many jobs (a Hydra multirun, local or on a cluster)
into one table.

Every ``metrics.json`` under ``DIR`` (one per evaluated scenario of a job: ``DIR/<job>/`` of a
multirun, ``DIR/<job>/<scenario>/`` of a suite, ``DIR/<job>/<axis>/<level>/`` of a sweep) becomes
one row per method, with what the job's ``config.yaml`` says it varied (faults, evaluation seed,
checkpoint). ``collected.csv`` holds those rows; ``collected.md`` groups them by ``variant`` (the
folder within a job: a suite's scenario, a sweep's level), scenario, faults and method and gives
each figure's mean over the jobs with the 95% t interval (the jobs of a multirun, which differ in
seed or checkpoint, are the replicates).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import yaml

from .evaluation import recorded, write_csv
from .stats import mean_std_ci

FIGURES = (  # (column, summary key, scale)
    ("tct_censored", "tct_censored_mean", 1.0),
    ("tct_censored_normalized", "tct_censored_normalized_mean", 1.0),
    ("ec_kj", "ec_mean", 1e-3),
    ("sr", "sr", 1.0),
    ("task_success", "task_success_mean", 100.0),
)


def _job_config(folder: Path, root: Path) -> dict:
    """The nearest ``config.yaml`` at or above ``folder`` (within ``root``): the job's settings."""
    for parent in [folder, *folder.parents]:
        path = parent / "config.yaml"
        if path.is_file():
            return yaml.safe_load(path.read_text()) or {}
        if parent == root:
            break
    return {}


def collect_rows(root: Path) -> list[dict]:
    """One row per method of every ``metrics.json`` under ``root``."""
    rows = []
    for path in sorted(Path(root).rglob("metrics.json")):
        data = json.loads(path.read_text())
        cfg = _job_config(path.parent, Path(root))
        where = path.parent.relative_to(root)
        parts = where.parts[1:] if where.parts and where.parts[0].isdigit() else where.parts  # without the job number
        for s in data["methods"]:
            row = {"folder": str(where), "variant": "/".join(parts), "scenario": data["scenario"], "method": s["method"],
                   "failures": (cfg.get("failures") or {}).get("name", ""), "eval_seed": (cfg.get("eval") or {}).get("seed", ""),
                   "checkpoint": cfg.get("checkpoint") or "", "episodes": s["episodes"]}
            for column, key, scale in FIGURES:
                row[column] = scale * recorded(s, key)
            rows.append(row)
    return rows


def collected_table(rows: Sequence[dict]) -> str:
    """Markdown: per result folder within a job (``variant``: a suite's scenario, a sweep's level),
    scenario, faults and method, each figure's mean over the jobs ± 95% t CI."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["variant"], r["scenario"], r["failures"], r["method"]), []).append(r)
    lines = [f"{len(rows)} rows from {len({r['folder'] for r in rows})} result folders; mean over jobs ± 95% t CI.", "",
             "| variant | scenario | faults | method | jobs | episodes | " + " | ".join(c for c, _, _ in FIGURES) + " |",
             "|---" * (6 + len(FIGURES)) + "|"]
    for (variant, scenario, failures, method), members in groups.items():
        cells = []
        for column, _, _ in FIGURES:
            mean, _, half = mean_std_ci([m[column] for m in members])
            cells.append(f"{mean:.3f} ± {half:.3f}" if column == "tct_censored_normalized" else f"{mean:.1f} ± {half:.1f}")
        lines.append(f"| {variant or '.'} | {scenario} | {failures} | {method} | {len(members)} | {sum(m['episodes'] for m in members)} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def collect(root: Path) -> str:
    """Write ``root/collected.csv`` and ``root/collected.md``; return the markdown. Raises
    ``FileNotFoundError`` naming ``root`` when it holds no results."""
    root = Path(root)
    rows = collect_rows(root)
    if not rows:
        raise FileNotFoundError(f"collect: no metrics.json under {root}")
    write_csv(root / "collected.csv", rows)
    table = collected_table(rows)
    (root / "collected.md").write_text(table + "\n")
    return table
