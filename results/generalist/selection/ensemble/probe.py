"""Ensemble probe (rule.txt): the fresh validation sets played by the mean action values of several
checkpoints, written like ``benchmarks/validate_checkpoints.py --per-scenario`` so that
``../marginal/summary.py`` reads them. Usage: python probe.py LABEL CKPT1 CKPT2 ...
"""
import sys
from pathlib import Path

import torch
from torch import nn

ROOT = Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT / "benchmarks"))
import validate_checkpoints as vc  # noqa: E402

from arl.algos.learned import LearnedPolicy  # noqa: E402


class MeanValues(nn.Module):
    """The mean of several acting networks' action values."""

    def __init__(self, nets: list[nn.Module]) -> None:
        super().__init__()
        self.nets = nn.ModuleList(nets)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.stack([net(obs) for net in self.nets]).mean(0)


def main() -> None:
    label, paths = sys.argv[1], sys.argv[2:]
    single = vc.make_policy

    def ensemble(algo, params, checkpoint, site):
        return LearnedPolicy(MeanValues([single(algo, params, checkpoint=p, site=site).net for p in paths]))

    vc.make_policy = ensemble
    out = ROOT / "results/generalist/selection/marginal"
    sys.argv = ["validate_checkpoints.py", "--distribution", "generalist", "--checkpoints", paths[0], "--fresh",
                "--per-scenario", str(out / f"fresh_{label}.csv")]
    vc.main()


if __name__ == "__main__":
    main()
