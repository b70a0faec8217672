"""Figures of evaluation results."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .evaluation import recorded  # noqa: E402


def bar_chart(summaries: Sequence[dict], path: Path, title: str = "") -> None:
    """Bars of censored TCT (in seconds and over the scenario's lower bound), EC, SR and task
    success per method, error bars = 95% CI of the mean."""
    names = [s["method"] for s in summaries]
    fig, axes = plt.subplots(1, 5, figsize=(20, 3.6))
    panels = [
        ("TCT, censored (s)", [s["tct_censored_mean"] for s in summaries], [s["tct_censored_ci95"] for s in summaries]),
        ("TCT, censored / lower bound", [recorded(s, "tct_censored_normalized_mean") for s in summaries],
         [recorded(s, "tct_censored_normalized_ci95") for s in summaries]),
        ("EC (kJ)", [s["ec_mean"] / 1000 for s in summaries], [s["ec_ci95"] / 1000 for s in summaries]),
        ("SR (%)", [s["sr"] for s in summaries], None),
        ("task success (%)", [100 * recorded(s, "task_success_mean") for s in summaries],
         [100 * recorded(s, "task_success_ci95") for s in summaries]),
    ]
    for ax, (label, values, err) in zip(axes, panels):
        ax.bar(names, values, yerr=err, capsize=4, color="#5a8fc2")
        ax.set_title(label)
        ax.tick_params(axis="x", rotation=30)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _series(path: Path) -> tuple[list[float], list[float]]:
    steps, values = [], []
    if path.is_file():
        for line in path.read_text().splitlines():
            step, value = line.split(",")
            steps.append(float(step))
            values.append(float(value))
    return steps, values


def training_curves(run_dir: Path, path: Path, title: str = "") -> None:
    """Training curves of a run folder's CSV logs: return per step, epsilon, evaluation TCT and EC."""
    scalars = Path(run_dir) / "logs" / "scalars"
    panels = [
        ("train/return_per_step", "mean reward per robot and step"),
        ("train/epsilon", "epsilon"),
        ("eval/tct_censored", "evaluation TCT, censored (s)"),
        ("eval/ec", "evaluation EC (J)"),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(16, 3.4))
    for ax, (name, label) in zip(axes, panels):
        steps, values = _series(scalars / f"{name}.csv")
        ax.plot(steps, values, marker="o" if name.startswith("eval") else None, markersize=3)
        ax.set_title(label)
        ax.set_xlabel("frames (site decision epochs)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def sweep_curves(rows: Sequence[dict], curves: Sequence[tuple[str, str, str, float]], path: Path, title: str = "") -> None:
    """One panel per curve (``rows``' column, its label), each method's mean against the fault
    level with its 95% CI as a band; ``rows`` are one axis's rows of ``arl.sweep.sweep_rows``."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    fig, axes = plt.subplots(1, len(curves), figsize=(4.4 * len(curves), 3.4))
    for ax, (column, _, label, _) in zip(axes, curves):
        for method in methods:
            mine = sorted((r for r in rows if r["method"] == method), key=lambda r: r["level"])
            x = [r["level"] for r in mine]
            y = [r[column] for r in mine]
            half = [r[f"{column}_ci95"] for r in mine]
            ax.plot(x, y, marker="o", markersize=3, label=method)
            ax.fill_between(x, [a - h for a, h in zip(y, half)], [a + h for a, h in zip(y, half)], alpha=0.2)
        ax.set_title(label)
        ax.set_xlabel("fault level")
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def interval_chart(points: Sequence[tuple[str, float, float, float]], path: Path, xlabel: str, title: str = "") -> None:
    """One horizontal line per (label, point, low, high): a point estimate with its interval,
    rliable's way of showing an aggregate with its confidence interval."""
    fig, ax = plt.subplots(figsize=(6.4, 0.5 * len(points) + 1.2))
    for i, (_, value, low, high) in enumerate(points):
        ax.plot([low, high], [i, i], color="#5a8fc2", linewidth=6, alpha=0.5, solid_capstyle="butt")
        ax.plot([value], [i], "o", color="#1f4e79")
    ax.set_yticks(range(len(points)), [p[0] for p in points])
    ax.invert_yaxis()
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def scale_curves(rows: Sequence[dict], columns: Sequence[tuple[str, str]], path: Path, title: str = "") -> None:
    """Each method's ``columns`` (row key, label) against the team size (log axes for time): one
    column of panels per block count; ``rows`` are ``arl.scalability.scalability_rows``."""
    sizes = sorted({r["blocks"] for r in rows})
    methods = list(dict.fromkeys(r["method"] for r in rows))
    fig, axes = plt.subplots(len(columns), len(sizes), figsize=(3.6 * len(sizes), 2.8 * len(columns)), squeeze=False)
    for j, blocks in enumerate(sizes):
        for i, (column, label) in enumerate(columns):
            ax = axes[i][j]
            for method in methods:
                mine = sorted((r for r in rows if r["blocks"] == blocks and r["method"] == method), key=lambda r: r["robots"])
                ax.plot([r["robots"] for r in mine], [r[column] for r in mine], marker="o", markersize=3, label=method)
            ax.set_xscale("log")
            teams = sorted({r["robots"] for r in rows if r["blocks"] == blocks})
            ax.set_xticks(teams, [str(n) for n in teams])
            ax.minorticks_off()
            if column.endswith("_ms"):
                ax.set_yscale("log")
            ax.set_title(f"{blocks} blocks: {label}", fontsize=9)
            ax.set_xlabel("robots")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
