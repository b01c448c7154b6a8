"""Choosing settings on meta_val: variants of a pipeline as renamed stage copies."""

import sys

import pytest
import yaml
from conftest import ROOT

from pipeline.config import load_config
from pipeline.runner import stage_versions

sys.path.insert(0, str(ROOT / "benchmarks"))
from meta_val import (  # noqa: E402
    Variant,
    paired_to_first,
    parse_variant,
    run_variants,
    sweep_variants,
    variant_spec,
)
from paired_runs import paired_runs  # noqa: E402

SPEC = yaml.safe_load((ROOT / "stages.yaml").read_text())


def test_parse_variant_reads_nested_keys_and_yaml_values():
    variant = parse_variant(
        "mix:gripper_trials.trials_per_task=1,gripper_wtl.policy_config.trial_conv_demo=steps"
    )
    assert variant.name == "mix"
    assert variant.overrides == {
        "gripper_trials": {"trials_per_task": 1},
        "gripper_wtl": {"policy_config": {"trial_conv_demo": "steps"}},
    }
    assert parse_variant("base") == Variant("base", {})
    lists = parse_variant("w:gripper_mil.policy_config.hidden_dims=[100,100],gripper_mil.lr=0.01")
    assert lists.overrides == {
        "gripper_mil": {"policy_config": {"hidden_dims": [100, 100]}, "lr": 0.01}
    }
    assert parse_variant("p@wtl_trial+mil:gripper_mil.lr=0.01").methods == ("wtl_trial", "mil")
    with pytest.raises(SystemExit, match="stage.key=value"):
        parse_variant("bad:gripper_trials=1")


def test_a_variant_copies_what_it_changes_and_what_depends_on_it(tmp_path):
    variant = parse_variant("one:gripper_trials.trials_per_task=1")
    spec, scores = variant_spec(SPEC, "gripper_eval", [variant])
    assert scores == ["gripper_eval__one"]
    copied = {name for name in spec["stages"] if name.endswith("__one")}
    assert copied == {
        "gripper_trials__one",
        "gripper_wtl__one",
        "gripper_rollouts__one",
        "gripper_eval__one",
    }
    stages = spec["stages"]
    assert stages["gripper_trials__one"]["params"]["trials_per_task"] == 1
    # the original stays as stages.yaml declares it
    original = SPEC["stages"]["gripper_trials"]["params"]["trials_per_task"]
    assert original != 1 and stages["gripper_trials"]["params"]["trials_per_task"] == original
    assert stages["gripper_wtl__one"]["deps"]["trials"] == "gripper_trials__one"
    val = stages["gripper_rollouts__one"]
    assert val["params"]["split"] == "meta_val" and val["deps"]["wtl"] == "gripper_wtl__one"
    assert val["deps"]["mil"] == "gripper_mil"  # unchanged upstream is shared
    assert stages["gripper_eval__one"]["deps"] == {"rollouts": "gripper_rollouts__one"}
    # nested overrides merge into the declared policy_config
    spec, _ = variant_spec(
        SPEC, "gripper_eval", [parse_variant("s:gripper_wtl.policy_config.trial_conv_demo=steps")]
    )
    config = spec["stages"]["gripper_wtl__s"]["params"]["policy_config"]
    assert config["trial_conv_demo"] == "steps" and config["trial_embedding"] == "temporal_conv"
    # the copies load, with presets, and leave every declared stage's version as it was
    path = tmp_path / "variants.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    for preset in ("default", "smoke", "vision"):
        before = stage_versions(load_config(ROOT / "stages.yaml", preset))
        after = stage_versions(load_config(path, preset))
        assert all(after[name]["version"] == facts["version"] for name, facts in before.items())
    # a preset that sets the overridden key (vision_cpu: 2 trials per task) yields to the variant
    path.write_text(yaml.safe_dump(variant_spec(SPEC, "gripper_eval", [variant])[0]))
    loaded = load_config(path, "vision_cpu")
    assert loaded.stages["gripper_trials"].params["trials_per_task"] == 2
    assert loaded.stages["gripper_trials__one"].params["trials_per_task"] == 1
    versions = stage_versions(loaded)
    assert versions["gripper_trials__one"]["version"] != versions["gripper_trials"]["version"]
    with pytest.raises(SystemExit, match="no stage named gripper_nope"):
        variant_spec(SPEC, "gripper_eval", [Variant("x", {"gripper_nope": {"lr": 1}})])


def test_a_variant_of_one_method_evaluates_and_copies_only_that_method():
    """pi_I's setting: its meta_val rollouts bind pi_I alone, and neither its trials nor
    pi_II are recomputed."""
    variant = Variant("p", {"gripper_wtl_trial": {"lr": 0.01}}, ("wtl_trial",))
    spec, _ = variant_spec(SPEC, "gripper_eval", [variant])
    copied = {name for name in spec["stages"] if name.endswith("__p")}
    assert copied == {"gripper_wtl_trial__p", "gripper_rollouts__p", "gripper_eval__p"}
    deps = spec["stages"]["gripper_rollouts__p"]["deps"]
    assert deps == {"demos": "gripper_demos", "wtl_trial": "gripper_wtl_trial__p"}
    # pi_II's variants bring the trial policy they re-try after
    spec, _ = variant_spec(SPEC, "gripper_eval", [Variant("w", {}, ("wtl",))])
    assert set(spec["stages"]["gripper_rollouts__w"]["deps"]) == {"demos", "wtl", "wtl_trial"}


def test_a_variant_scores_the_training_tasks_on_request_and_never_meta_test():
    """``--split meta_train``: the variant's rollouts run on the tasks its policies trained
    on (a generalisation gap, or none); meta-test is refused by name."""
    variant = Variant("fit", {}, ("wtl",))
    spec, _ = variant_spec(SPEC, "gripper_eval", [variant], split="meta_train")
    assert spec["stages"]["gripper_rollouts__fit"]["params"]["split"] == "meta_train"
    assert spec["stages"]["gripper_rollouts"]["params"]["split"] == "meta_test"  # as declared
    with pytest.raises(SystemExit, match="'meta_test' is not one of meta_val, meta_train"):
        variant_spec(SPEC, "gripper_eval", [variant], split="meta_test")


def test_a_variant_follows_the_presets_wiring(tmp_path):
    """vision_cpu trains on the keypoint demos (a preset's rebinding): a variant of the
    keypoint encoder copies everything between it and the meta_val rollouts."""
    variant = parse_variant("enc:gripper_keypoint_encoder.steps=4000")
    spec, _ = variant_spec(SPEC, "gripper_eval", [variant], "vision_cpu")
    copied = {name.removesuffix("__enc") for name in spec["stages"] if name.endswith("__enc")}
    assert {"gripper_keypoint_encoder", "gripper_keypoint_demos", "gripper_bc"} <= copied
    assert {"gripper_trials", "gripper_wtl", "gripper_rollouts", "gripper_eval"} <= copied
    assert "gripper_demos" not in copied and "gripper_mil_maml" not in copied
    path = tmp_path / "variants.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    config = load_config(path, "vision_cpu")
    assert config.stages["gripper_keypoint_encoder__enc"].params["steps"] == 4000
    assert config.stages["gripper_rollouts__enc"].deps["demos"] == "gripper_keypoint_demos__enc"
    assert config.stages["gripper_mil__enc"].deps["demos"] == "gripper_keypoint_demos__enc"
    versions = stage_versions(config)
    assert versions["gripper_rollouts__enc"]["version"] != versions["gripper_rollouts"]["version"]
    # the unchanged stages keep the preset's versions
    before = stage_versions(load_config(ROOT / "stages.yaml", "vision_cpu"))
    assert all(versions[name]["version"] == f["version"] for name, f in before.items())


def test_the_sweep_is_the_same_grid_for_every_method():
    stages = ["gripper_bc", "gripper_wtl", "reacher_mil_maml"]
    variants = sweep_variants(SPEC, stages, [10, 20], [1e-3, 3e-3])
    by_stage = {s: [v for v in variants if v.name.startswith(s + "_")] for s in stages}
    assert len(by_stage["gripper_bc"]) == len(by_stage["gripper_wtl"]) == 4  # K x lr
    assert len(by_stage["reacher_mil_maml"]) == 2  # an MSE head: lrs only
    # a setting the pipeline already has reuses its checkpoints (no override)
    declared = next(v for v in by_stage["gripper_bc"] if v.name == "gripper_bc_lr0.001_k10")
    assert declared.overrides == {} and declared.methods == ("bc",)
    other = next(v for v in by_stage["gripper_bc"] if v.name == "gripper_bc_lr0.003_k20")
    assert other.overrides == {"gripper_bc": {"lr": 3e-3, "policy_config": {"mdn_components": 20}}}


def test_a_meta_val_evaluation_reuses_the_pipeline_and_scores_meta_val_tasks(
    smoke_pipeline, monkeypatch
):
    _, out, paths = smoke_pipeline
    monkeypatch.chdir(ROOT)
    runs = run_variants(
        [Variant("base"), Variant("again", {}, ("wtl",))],
        "gripper_eval",
        str(ROOT / "stages.yaml"),
        "smoke",
        str(out),
    )
    rows = runs["base"]["results"]["gripper_state"]
    # the same checkpoints on the same tasks and seeds: a paired difference of exactly 0
    paired = paired_to_first(runs, replicates=200)
    assert set(paired) == {"again"} and set(paired["again"]) == {"wtl", "wtl_trial"}
    assert paired["again"]["wtl"]["mean"] == 0 and paired["again"]["wtl"]["ci95"] == [0, 0]
    tasks = yaml.safe_load((paths["gripper_demos"] / "meta" / "wtl_tasks.json").read_text())
    n_val = sum(task["split"] == "meta_val" for task in tasks["tasks"])
    assert n_val > 0 and rows["wtl"]["n_tasks"] == n_val
    assert {"bc", "mil", "wtl_trial", "wtl", "expert"} <= set(rows)
    # benchmarks/paired_runs.py pairs what both runs scored on the same grid, and says
    # which methods it could not pair: those one run lacks, and all of them across splits
    base, again = runs["base"]["rollouts"], runs["again"]["rollouts"]
    between = paired_runs([base, again])[str(again)]
    assert set(between["paired"]) == {"wtl", "wtl_trial"}
    assert between["paired"]["wtl"]["mean"] == 0
    assert {"bc", "mil"} <= set(between["not_paired"])
    across = paired_runs([paths["gripper_rollouts"], base])[str(base)]
    assert across["paired"] == {} and {"bc", "mil", "wtl"} <= set(across["not_paired"])


def test_a_variant_rebinds_an_input_and_copies_what_reads_it(tmp_path):
    """``stage.deps.role=upstream`` is wiring, not a param: pi_II warm-started from MIL is a
    copy of pi_II with the new input, and the trials it re-tries after stay shared; ``null``
    unbinds a preset's input (vision_cpu's pi_II from scratch)."""
    variant = parse_variant("warm@wtl:gripper_wtl.deps.init=gripper_mil")
    spec, _ = variant_spec(SPEC, "gripper_eval", [variant])
    copied = {name.removesuffix("__warm") for name in spec["stages"] if name.endswith("__warm")}
    assert copied == {"gripper_wtl", "gripper_rollouts", "gripper_eval"}
    assert "init" not in spec["stages"]["gripper_wtl__warm"]["params"]
    path = tmp_path / "variants.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    config = load_config(path, "default")
    assert config.stages["gripper_wtl__warm"].deps == {
        "demos": "gripper_demos_4_per_task",
        "trials": "gripper_trials",
        "init": "gripper_mil",
    }
    assert config.stages["gripper_rollouts__warm"].deps["wtl"] == "gripper_wtl__warm"
    versions = stage_versions(config)
    assert versions["gripper_wtl__warm"]["version"] != versions["gripper_wtl"]["version"]

    cold = parse_variant("cold@wtl:gripper_wtl.deps.init=null")
    path.write_text(yaml.safe_dump(variant_spec(SPEC, "gripper_eval", [cold], "vision_cpu")[0]))
    config = load_config(path, "vision_cpu")
    assert config.stages["gripper_wtl"].deps["init"] == "gripper_wtl_trial_of_mil"
    assert config.stages["gripper_wtl__cold"].deps == {  # the preset's other wiring kept
        "demos": "gripper_keypoint_demos",
        "trials": "gripper_trials",
    }
    with pytest.raises(SystemExit, match="no stage named"):
        variant_spec(SPEC, "gripper_eval", [parse_variant("x:gripper_wtl.deps.init=nope")])
    with pytest.raises(SystemExit, match="expected role=stage"):
        variant_spec(SPEC, "gripper_eval", [parse_variant("x:gripper_wtl.deps=gripper_mil")])
