"""pi_I made from MIL's checkpoints is the pi_I a training at MIL's settings makes."""

import json

import pytest

from pipeline.registry import get_stage
from pipeline.runner import StageContext
from policies.factory import PolicyLoadError, load_policy


def _run(fn_name: str, params: dict, inputs: dict, output, processes: int = 1) -> None:
    registered = get_stage(fn_name)
    output.mkdir()
    ctx = StageContext("test", "v", output, inputs, {}, True, processes)
    registered.fn(registered.params_type(**params), ctx)


def _files(root):
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def test_pi_i_from_mil_is_pi_i_trained_at_mils_settings(smoke_pipeline, tmp_path):
    config, _, paths = smoke_pipeline
    mil = config.stages["gripper_mil"]
    made = tmp_path / "of_mil"
    _run("sampling_policy", {}, {"policy": paths["gripper_mil"]}, made)
    trained = tmp_path / "trained"
    inputs = {role: paths[upstream] for role, upstream in mil.deps.items()}
    _run("train_policy", {**mil.params, "policy": "wtl_trial"}, inputs, trained)
    ours, theirs = _files(made), _files(trained)
    # every checkpoint file (config, weights, processors, snapshots, loss logs) byte for byte
    assert ours.keys() == theirs.keys()
    assert [f for f in theirs if f != "training.json" and ours[f] != theirs[f]] == []
    assert json.loads(ours["training.json"])["policy"] == "wtl_trial"
    seeds = sorted(p.name for p in made.iterdir() if p.is_dir())
    assert seeds == [f"seed_{s}" for s in mil.params["seeds"]] and seeds
    policy = load_policy(made / seeds[0], "wtl_trial")
    assert policy.config.sample_actions
    with pytest.raises(PolicyLoadError, match="expected wtl_mil"):  # only MIL's checkpoints
        _run("sampling_policy", {}, {"policy": paths["gripper_bc"]}, tmp_path / "of_bc")
