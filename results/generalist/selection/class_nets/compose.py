"""Policies composed from two trained iql checkpoints A and B (diagnostics of class_nets.md; the
composed policy needs two trainings, so it is never a candidate itself).

    python compose.py splice A.pt B.pt 6,7,8,9 OUT.pt   # robots 6..9 act by B's networks, the others by A's
    python compose.py class A.pt B.pt OUT.pt            # an algo.nets=class policy: standard robots by A's
                                                        # networks, heavy carriers by B's (same robot index)
"""
import sys

import torch


def load(path: str) -> dict:
    blob = torch.load(path, weights_only=False)
    blob.pop("state", None)  # the policy only: not a checkpoint to resume
    return blob


def splice(a: str, b: str, robots: str, out: str) -> None:
    blob, other = load(a), load(b)
    idx = [int(i) for i in robots.split(",")]
    for key, value in blob["policy"].items():
        value[idx] = other["policy"][key][idx]
    torch.save(blob, out)


def by_class(a: str, b: str, out: str) -> None:
    blob, heavy = load(a), load(b)
    if blob["meta"]["algo_cfg"].get("nets", "robot") != "robot":
        sys.exit(f"compose.py: {a} already has class networks")
    policy = {}
    for key, value in blob["policy"].items():
        rest = key.split("module.", 1)[1]
        policy[f"module.standard.{rest}"] = value
        policy[f"module.heavy.{rest}"] = heavy["policy"][key]
    blob["policy"] = policy
    blob["meta"]["algo_cfg"]["nets"] = "class"
    torch.save(blob, out)


if __name__ == "__main__":
    mode, *args = sys.argv[1:]
    {"splice": splice, "class": by_class}[mode](*args)
