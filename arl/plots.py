"""Figures of evaluation results."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def bar_chart(summaries: Sequence[dict], path: Path, title: str = "") -> None:
    """Bars of censored TCT, EC and SR per method, error bars = 95% CI of the mean."""
    names = [s["method"] for s in summaries]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    panels = [
        ("TCT, censored (s)", [s["tct_censored_mean"] for s in summaries], [s["tct_censored_ci95"] for s in summaries]),
        ("EC (kJ)", [s["ec_mean"] / 1000 for s in summaries], [s["ec_ci95"] / 1000 for s in summaries]),
        ("SR (%)", [s["sr"] for s in summaries], None),
    ]
    for ax, (label, values, err) in zip(axes, panels):
        ax.bar(names, values, yerr=err, capsize=4, color="#5a8fc2")
        ax.set_title(label)
        ax.tick_params(axis="x", rotation=30)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
