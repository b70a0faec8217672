"""Ablation studies (issue 11 §4): the shipped studies and their variants compose, bad studies are
refused with the field named, and the statistics of the summary on hand-made rows."""

import numpy as np
import pytest

from arl.ablation import ablation_from_dict, load_ablation, summarize
from arl.cli import validate_command_line
from arl.configs import shipped
from arl.envs.config import ConfigError
from arl.train import TrainConfig


@pytest.mark.parametrize("name", shipped("ablation"))
def test_every_variant_of_the_shipped_studies_composes_in_full_and_quick_mode(name):
    study = load_ablation(name)
    for ab in (study, study.quick_mode()):
        assert ab.reference in ab.variants and len(ab.seeds) >= 2
        for overrides in ab.variants.values():
            validate_command_line("train", [*ab.base, *overrides, "seed=0"], multirun=False)
    assert len(study.seeds) >= 3 and study.episodes >= 20
    assert study.eval_seed != TrainConfig().eval_seed  # test seeds, not the selection seeds best.pt is chosen on


BASE = {"base": ["algo=iql", "env=site_small"], "variants": {"a": [], "b": ["reward=no_time"]}}


@pytest.mark.parametrize("change, field", [
    ({"base": ["env=site_small"]}, "base"),
    ({"base": ["algo=ptq"]}, "base"),
    ({"variants": {}}, "variants"),
    ({"variants": {"a": "reward=no_time"}}, "variants.a"),
    ({"seeds": []}, "seeds"),
    ({"reference": "c"}, "reference"),
    ({"classical": ["iql"]}, "classical"),
    ({"episodes": 0}, "episodes"),
    ({"steps": 3}, "unknown key"),
])
def test_bad_studies_are_refused_naming_the_field(change, field):
    with pytest.raises(ConfigError, match=field):
        ablation_from_dict({**BASE, **change}, "t")


def test_summary_statistics_on_hand_made_rows():
    ab = ablation_from_dict({**BASE, "seeds": [0, 1, 2], "classical": ["ptq"]}, "t")
    rows = [{"variant": v, "seed": s, "scenario": c, "tct_norm": base + s * 0.1 + j, "ec_kj": 1.0, "sr": 100.0}
            for v, base in (("a", 1.0), ("b", 2.0)) for s in (0, 1, 2) for j, c in enumerate(("x", "y"))]
    rows += [{"variant": "ptq", "seed": "-", "scenario": c, "tct_norm": 3.0, "ec_kj": 2.0, "sr": 50.0} for c in ("x", "y")]
    rows.append({"variant": "ptq", "seed": "-", "scenario": "z", "tct_norm": 99.0, "ec_kj": 2.0, "sr": 0.0})  # only ptq played z
    out = {s["variant"]: s for s in summarize(ab, rows)}
    # a: per-seed means 1.5, 1.6, 1.7; b is a shifted by exactly 1
    assert out["a"]["mean"] == pytest.approx(1.6) and out["a"]["std"] == pytest.approx(0.1)
    assert out["b"]["mean"] == pytest.approx(2.6) and np.isnan(out["a"]["welch_p"])
    assert out["b"]["welch_t"] > 0 and out["b"]["welch_p"] < 0.001 and out["b"]["holm_p"] == out["b"]["welch_p"]  # one test: no adjustment
    assert out["a"]["ci_low"] <= out["a"]["iqm"] <= out["a"]["ci_high"]
    assert out["a"]["iqm"] == pytest.approx(1.6)  # the middle half of {1, 1.1, 1.2, 2, 2.1, 2.2}: 1.2, 2 (and halves of 1.1, 2.1)
    assert out["ptq"]["classical"] and out["ptq"]["seeds"] == 1 and out["ptq"]["sr"] == 50.0 and out["ptq"]["mean"] == 3.0


def test_a_finished_run_is_not_repeated_and_an_interrupted_one_is_retrained(tmp_path, monkeypatch):
    import arl.ablation as ablation

    study = load_ablation("reward").quick_mode()
    ab = ablation_from_dict({**ablation._as_dict(study), "variants": {"hierarchical": ["reward=hierarchical"]},
                             "seeds": [0], "classical": [], "quick": {}}, "t")
    ablation.run_ablation(ab, tmp_path)
    run = ablation.run_folder(tmp_path, "hierarchical", 0)
    assert (run / ablation.TRAINED).exists() and (run / "checkpoints" / "best.pt").exists()
    assert not (run / "checkpoints" / "last.pt").exists()  # the replay buffer does not stay on disk

    trained = []
    monkeypatch.setattr(ablation, "_train", lambda folder, overrides: trained.append(folder))
    rows = ablation.run_ablation(ab, tmp_path)
    assert trained == [] and {r["variant"] for r in rows} == {"hierarchical"}
    (run / ablation.TRAINED).unlink()  # as a run stopped mid-training leaves it: best.pt, no marker
    ablation.run_ablation(ab, tmp_path)
    assert trained == [run]
