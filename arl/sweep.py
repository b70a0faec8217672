"""Fault sweeps: every method on one scenario at each level of a fault, on the same episodes
(``arl benchmark sweep=NAME``; issue 11 §2).

A sweep is ``configs/sweep/NAME.yaml`` (a Hydra group: ``sweep=NAME``): a ``name``, a ``doc`` and
``axes``, a mapping from each axis's name to the ``faults`` field it varies (``field``) and the
``values`` it takes. Axes are varied one at a time from the scenario's own settings (every other
fault field stays as the scenario, or ``failures=``, sets it). Every level plays the same episode
seeds for every method, so the curves of two methods differ by their decisions only. Outputs:
``DIR/AXIS/LEVEL/`` (each level's ``metrics.json``, ``episodes.csv``, ``table.md``), ``sweep.csv``
and ``sweep.md`` (per axis, level and method: SR, task success, censored TCT and EC with their 95%
CIs over episodes) and ``AXIS.png`` (those four against the level, CI bands).
"""

from __future__ import annotations

import csv
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from .configs import config_file, shipped
from .envs.config import ConfigError, FaultConfig, SiteConfig, load_scenario
from .evaluation import Evaluation, recorded, write_csv

FAULT_FIELDS = tuple(f.name for f in dataclasses.fields(FaultConfig))
CURVES = (  # (column, summary key, label, scale)
    ("sr", "sr", "SR (%)", 1.0),
    ("task_success", "task_success_mean", "task success (%)", 100.0),
    ("tct_censored", "tct_censored_mean", "TCT, censored (s)", 1.0),
    ("ec", "ec_mean", "EC (kJ)", 1e-3),
)


@dataclass(frozen=True)
class Axis:
    name: str
    field: str  # a FaultConfig field
    values: tuple[float, ...]


@dataclass(frozen=True)
class Sweep:
    name: str
    doc: str
    axes: tuple[Axis, ...]

    def levels(self, site: SiteConfig) -> list[tuple[Axis, float, SiteConfig]]:
        """Every (axis, value, scenario with that fault value), axis by axis."""
        out = []
        for axis in self.axes:
            for value in axis.values:
                faults = {**dataclasses.asdict(site.faults), axis.field: value}
                try:
                    out.append((axis, value, load_scenario(site, faults=faults)))
                except ConfigError as exc:
                    raise ConfigError(f"sweep {self.name}: axes.{axis.name}: value {value!r}: {exc}") from None
        return out


def sweep_from_dict(data: Any, label: str) -> Sweep:
    """Validate ``{name, doc?, axes: {AXIS: {field, values}}}``."""
    if not isinstance(data, Mapping) or not isinstance(data.get("axes"), Mapping) or not data["axes"]:
        raise ConfigError(f"sweep {label}: must hold a mapping with a non-empty 'axes' mapping")
    axes = []
    for name, entry in data["axes"].items():
        where = f"sweep {label}: axes.{name}"
        if not isinstance(entry, Mapping) or set(entry) != {"field", "values"}:
            raise ConfigError(f"{where}: must be a mapping with 'field' and 'values'")
        if entry["field"] not in FAULT_FIELDS:
            raise ConfigError(f"{where}.field: {entry['field']!r} unknown (allowed: {', '.join(FAULT_FIELDS)})")
        values = entry["values"]
        if not isinstance(values, Sequence) or isinstance(values, str) or not values:
            raise ConfigError(f"{where}.values: give a non-empty list of numbers")
        axes.append(Axis(str(name), str(entry["field"]), tuple(float(v) for v in values)))
    return Sweep(str(data.get("name", label)), str(data.get("doc", "")), tuple(axes))


def load_sweep(sweep: str | Path | Mapping[str, Any]) -> Sweep:
    """A shipped sweep (``configs/sweep/NAME.yaml``), a YAML path, or the mapping Hydra composed."""
    if isinstance(sweep, Mapping):
        return sweep_from_dict(sweep, str(sweep.get("name", "?")))
    path = config_file(sweep, "sweep")
    if not path.exists():
        raise ConfigError(f"sweep: {str(sweep)!r} unknown (allowed: {', '.join(shipped('sweep'))}, or a .yaml path)")
    return sweep_from_dict(yaml.safe_load(path.read_text()), path.stem)


def level_folder(axis: Axis, value: float) -> str:
    """``AXIS/LEVEL`` (the level as written in the sweep, e.g. ``downtime/0.2``)."""
    return f"{axis.name}/{value:g}"


def sweep_rows(results: Sequence[tuple[Axis, float, Sequence[Evaluation]]]) -> list[dict]:
    """One row per axis, level and method: each curve's mean and 95% CI half-width over episodes."""
    rows = []
    for axis, value, evaluations in results:
        for e in evaluations:
            s = e.summary()
            row: dict = {"axis": axis.name, "field": axis.field, "level": value, "method": e.method, "episodes": s["episodes"]}
            for column, key, _, scale in CURVES:
                row[column] = scale * recorded(s, key)
                half = 0.0 if key == "sr" else scale * recorded(s, key.replace("_mean", "_ci95"))
                row[f"{column}_ci95"] = half
            rows.append(row)
    return rows


def sweep_table(sweep: Sweep, rows: Sequence[dict]) -> str:
    """Markdown: per axis, a table of every method's curves at every level."""
    lines = [f"Sweep `{sweep.name}`: {sweep.doc}", "Mean ± 95% CI half-width over episodes; the same episode seeds at every level."]
    for axis in sweep.axes:
        lines += ["", f"### {axis.name} (`faults.{axis.field}`)", "",
                  "| level | method | SR (%) | task success (%) | TCT, censored (s) | EC (kJ) |", "|---|---|---|---|---|---|"]
        for r in (r for r in rows if r["axis"] == axis.name):
            lines.append(f"| {r['level']:g} | {r['method']} | {r['sr']:.1f} | {r['task_success']:.1f} ± {r['task_success_ci95']:.1f} "
                         f"| {r['tct_censored']:.1f} ± {r['tct_censored_ci95']:.1f} | {r['ec']:.1f} ± {r['ec_ci95']:.1f} |")
    return "\n".join(lines)


def write_sweep(out: Path, sweep: Sweep, results: Sequence[tuple[Axis, float, Sequence[Evaluation]]]) -> str:
    """Write ``sweep.csv``, ``sweep.md`` and one ``AXIS.png`` per axis; return the markdown (the
    per-level tables are written by the caller into ``out/AXIS/LEVEL/``)."""
    from .plots import sweep_curves

    rows = sweep_rows(results)
    write_csv(out / "sweep.csv", rows)
    table = sweep_table(sweep, rows)
    (out / "sweep.md").write_text(table + "\n")
    for axis in sweep.axes:
        sweep_curves([r for r in rows if r["axis"] == axis.name], CURVES, out / f"{axis.name}.png",
                     title=f"{sweep.name}: {axis.name} (faults.{axis.field})")
    return table


def read_sweep_rows(folder: Path) -> list[dict]:
    """The rows of a sweep's ``sweep.csv`` (numbers as floats)."""
    with open(folder / "sweep.csv", newline="") as fh:
        return [{k: v if k in ("axis", "field", "method") else float(v) for k, v in r.items()} for r in csv.DictReader(fh)]


def compare_sweeps(folders: Mapping[str, Path], method: str) -> str:
    """Markdown: per axis and level, the best classical method of the first sweep (lowest censored
    TCT) against ``method`` in each labelled sweep (agents trained differently, on the same
    episodes), censored TCT ± 95% CI and SR."""
    from .suite import CLASSICAL

    sweeps = {label: read_sweep_rows(folder) for label, folder in folders.items()}
    first = next(iter(sweeps.values()))
    cell = lambda r: f"{r['tct_censored']:.1f} ± {r['tct_censored_ci95']:.1f} ({r['sr']:.0f})"  # noqa: E731
    lines = ["Censored TCT (s) ± 95% CI half-width over episodes, SR (%) in brackets; the same episodes in every sweep.",
             "", "| axis | level | best classical | " + " | ".join(f"{method} ({label})" for label in sweeps) + " |",
             "|---|---|---|" + "---|" * len(sweeps)]
    for axis, level in dict.fromkeys((r["axis"], r["level"]) for r in first):
        here = [r for r in first if (r["axis"], r["level"]) == (axis, level) and r["method"] in CLASSICAL]
        best = min(here, key=lambda r: r["tct_censored"])
        mine = []
        for label, rows in sweeps.items():
            found = [r for r in rows if (r["axis"], r["level"], r["method"]) == (axis, level, method)]
            if not found:
                raise ValueError(f"sweep {label!r}: no {method} at {axis} = {level:g}")
            mine.append(cell(found[0]))
        lines.append(f"| {axis} | {level:g} | {best['method']} {cell(best)} | " + " | ".join(mine) + " |")
    return "\n".join(lines)
