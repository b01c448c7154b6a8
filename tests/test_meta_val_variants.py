"""Choosing settings on meta_val: variants of the gripper pipeline as renamed stage copies."""

import sys

import pytest
import yaml
from conftest import ROOT

from pipeline.config import load_config
from pipeline.runner import stage_versions

sys.path.insert(0, str(ROOT / "benchmarks"))
from gripper_meta_val import parse_variant, run_variants, variant_spec  # noqa: E402
from gripper_val_sweep import sweep_variants  # noqa: E402

SPEC = yaml.safe_load((ROOT / "stages.yaml").read_text())


def test_parse_variant_reads_nested_keys_and_yaml_values():
    name, overrides = parse_variant(
        "mix:gripper_trials.trials_per_task=1,gripper_wtl.policy_config.trial_conv_demo=steps"
    )
    assert name == "mix"
    assert overrides == {
        "gripper_trials": {"trials_per_task": 1},
        "gripper_wtl": {"policy_config": {"trial_conv_demo": "steps"}},
    }
    assert parse_variant("base") == ("base", {})
    with pytest.raises(SystemExit, match="stage.key=value"):
        parse_variant("bad:gripper_trials=1")


def test_a_variant_copies_what_it_changes_and_what_depends_on_it(tmp_path):
    spec, evals = variant_spec(SPEC, [parse_variant("one:gripper_trials.trials_per_task=1")])
    assert evals == ["gripper_eval__one"]
    copied = {name for name in spec["stages"] if name.endswith("__one")}
    assert copied == {"gripper_trials__one", "gripper_wtl__one", "gripper_eval__one"}
    stages = spec["stages"]
    assert stages["gripper_trials__one"]["params"]["trials_per_task"] == 1
    assert stages["gripper_trials"]["params"]["trials_per_task"] == 2  # the original stays
    assert stages["gripper_wtl__one"]["deps"]["trials"] == "gripper_trials__one"
    val = stages["gripper_eval__one"]
    assert val["params"]["split"] == "meta_val" and val["deps"]["wtl"] == "gripper_wtl__one"
    assert val["deps"]["mil"] == "gripper_mil"  # unchanged upstream is shared
    # nested overrides merge into the declared policy_config
    spec, _ = variant_spec(
        SPEC, [parse_variant("s:gripper_wtl.policy_config.trial_conv_demo=steps")]
    )
    config = spec["stages"]["gripper_wtl__s"]["params"]["policy_config"]
    assert config["trial_conv_demo"] == "steps" and config["trial_embedding"] == "temporal_conv"
    # the copies load, with presets, and leave every declared stage's version as it was
    path = tmp_path / "variants.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    for preset in ("default", "smoke"):
        before = stage_versions(load_config(ROOT / "stages.yaml", preset))
        after = stage_versions(load_config(path, preset))
        assert all(after[name]["version"] == facts["version"] for name, facts in before.items())
    with pytest.raises(SystemExit, match="no stage named gripper_nope"):
        variant_spec(SPEC, [("x", {"gripper_nope": {"lr": 1}})])


def test_the_sweep_overrides_only_stages_not_already_at_the_setting():
    [(name, overrides)] = sweep_variants(SPEC, [(10, 3e-3)])
    assert name == "k10_lr0.003"
    # pi_II is declared at lr 3e-3 with K 10: reused; the others train at 1e-3
    assert set(overrides) == {"gripper_bc", "gripper_mil", "gripper_wtl_trial"}


def test_a_meta_val_evaluation_reuses_the_pipeline_and_scores_meta_val_tasks(
    smoke_pipeline, monkeypatch
):
    _, out, paths = smoke_pipeline
    monkeypatch.chdir(ROOT)
    results = run_variants([("base", {})], str(ROOT / "stages.yaml"), "smoke", str(out))
    rows = results["base"]["gripper_state"]
    tasks = yaml.safe_load((paths["gripper_demos"] / "meta" / "wtl_tasks.json").read_text())
    n_val = sum(task["split"] == "meta_val" for task in tasks["tasks"])
    assert n_val > 0 and rows["wtl"]["n_tasks"] == n_val
    assert {"bc", "mil", "wtl_trial", "wtl", "expert"} <= set(rows)
