"""Data-parallel training: 2 accelerate processes on the CPU (gloo) against one process."""

import csv

import pytest
import torch
from safetensors.torch import load_file

from pipeline.methods import method
from pipeline.registry import get_stage
from pipeline.runner import StageContext
from pipeline.typecheck import FieldError
from policies.factory import get_policy_class

# the same global batch and seed in 2 processes: each step's gradient is the same mean over
# the same tasks, summed in another order, so the runs part only by float rounding
LOSS_RTOL = 1e-4
WEIGHT_ATOL = 1e-4


def _train(smoke_pipeline, tmp_path, stage: str, **overrides):
    config, _, paths = smoke_pipeline
    spec = config.stages[stage]
    registered = get_stage(spec.fn)
    params = {**spec.params, "seeds": [0], "snapshots": 0, "log_every": 1, **overrides}
    inputs = {role: paths[upstream] for role, upstream in spec.deps.items()}
    output = tmp_path / f"{stage}_{params['data_parallel']}"
    output.mkdir()
    ctx = StageContext(stage, "dp", output, inputs, {}, True, 1)
    registered.fn(registered.params_type(**params), ctx)
    return output / "seed_0"


def _losses(seed_dir) -> list[float]:
    with open(seed_dir / "train_log.csv") as f:
        return [float(row["loss"]) for row in csv.DictReader(f)]


@pytest.mark.parametrize("stage", ["reacher_wtl"])  # pi_II: demo and trial contexts
def test_two_accelerate_processes_follow_the_single_process_run(smoke_pipeline, tmp_path, stage):
    one = _train(smoke_pipeline, tmp_path, stage, data_parallel=1)
    two = _train(smoke_pipeline, tmp_path, stage, data_parallel=2)
    assert len(_losses(two)) == len(_losses(one)) == 20
    assert _losses(two) == pytest.approx(_losses(one), rel=LOSS_RTOL)
    a, b = load_file(one / "model.safetensors"), load_file(two / "model.safetensors")
    assert a.keys() == b.keys()
    for key in a:
        assert torch.allclose(a[key], b[key], atol=WEIGHT_ATOL), key
    config, _, _ = smoke_pipeline
    policy_type = method(config.stages[stage].params["policy"]).policy_type
    loaded = get_policy_class(policy_type).from_pretrained(two)  # the single-process format
    state = loaded.state_dict()
    assert all(torch.equal(state[k].cpu(), v) for k, v in b.items())
    assert not list(two.parent.glob(".data_parallel_*"))  # the launch's job files are gone


def test_data_parallel_must_split_the_global_batch_evenly(smoke_pipeline):
    config, _, _ = smoke_pipeline
    spec = config.stages["reacher_mil"]
    with pytest.raises(FieldError, match="data_parallel.*batch_tasks 8"):
        get_stage(spec.fn).params_type(**{**spec.params, "data_parallel": 3})
