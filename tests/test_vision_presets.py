"""The vision presets as stages.yaml declares them: the paper-scale end-to-end policies still
build and train (a step each, on tiny synthetic frames), and the CPU preset's policies read
exactly the gripper's state and its keypoint encoder's keypoints."""

from pathlib import Path

import numpy as np
import pytest
import torch

from pipeline.config import load_config
from pipeline.episode_bank import EpisodeBank
from pipeline.meta_batches import ImitationSampler, RetrialSampler
from pipeline.methods import method
from pipeline.tasks import TaskRecord
from policies.contextual.context import to_tensors
from policies.factory import make_policy

ROOT = Path(__file__).resolve().parent.parent
STATE_DIM, ACTION_DIM, HORIZON = 25, 7, 45


def _bank(episodes: int, tasks: list[TaskRecord], columns: dict, rng) -> EpisodeBank:
    return EpisodeBank(
        states=rng.standard_normal((episodes, HORIZON, STATE_DIM)).astype(np.float32),
        actions=rng.uniform(-1, 1, (episodes, HORIZON, ACTION_DIM)).astype(np.float32),
        rewards=np.zeros((episodes, HORIZON), np.float32),
        lengths=np.full(episodes, HORIZON),
        success=np.zeros(episodes, bool),
        step_success=np.zeros((episodes, HORIZON), bool),
        images=rng.integers(0, 256, (episodes, HORIZON, 3, 100, 100), dtype=np.uint8),
        columns=columns,
        tasks=tasks,
        header={},
    )


@pytest.mark.parametrize("stage", ["gripper_bc", "gripper_mil", "gripper_wtl_trial", "gripper_wtl"])
def test_vision_paper_policies_build_and_take_a_training_step(stage):
    params = load_config(ROOT / "stages.yaml", "vision_paper").stages[stage].params
    assert params["steps"] == 60000 and params["seeds"] == [0, 1, 2, 3, 4]  # the paper's
    rng = np.random.default_rng(0)
    tasks = [TaskRecord(i, "meta_train", {}, "", [2 * i, 2 * i + 1]) for i in range(2)]
    demos = _bank(4, tasks, {"task_id": np.repeat(np.arange(2), 2)}, rng)
    torch.manual_seed(0)
    policy = make_policy(
        method(params["policy"]).policy_type, STATE_DIM, ACTION_DIM, **params["policy_config"]
    )
    assert policy.config.uses_images and policy.config.state_dims == list(range(7))
    if params["policy"] == "wtl":
        trials = _bank(
            2,
            tasks,
            {
                "task_id": np.arange(2),
                "policy_seed": np.zeros(2),
                "cond_episode_index": np.array([0, 2]),
            },
            rng,
        )
        sampler = RetrialSampler(demos, trials, policy.config, 0, target_steps=2)
    else:
        sampler = ImitationSampler(demos, policy.config, target_steps=2)
    loss, _ = policy(to_tensors(sampler.sample(1, rng), "cpu"))
    loss.backward()
    assert torch.isfinite(loss)
    assert policy.frame_encoder.net[0].weight.grad.abs().sum() > 0  # the CNN learns end to end


def test_vision_cpu_policies_read_the_gripper_state_and_every_keypoint():
    config = load_config(ROOT / "stages.yaml", "vision_cpu")
    keypoints = config.stages["gripper_keypoint_encoder"].params["keypoints"]
    assert config.stages["gripper_demos"].params["images"]
    wanted = [*range(7), *range(STATE_DIM, STATE_DIM + 2 * keypoints)]
    for name in ("gripper_bc", "gripper_mil", "gripper_wtl_trial", "gripper_wtl"):
        stage = config.stages[name]
        assert stage.deps["demos"] == "gripper_keypoint_demos", name
        assert stage.params["policy_config"]["state_dims"] == wanted, name
        assert not stage.params["policy_config"].get("image_key"), name  # no pixels
    for name in ("gripper_trials", "gripper_rollouts"):
        assert config.stages[name].deps["demos"] == "gripper_keypoint_demos", name
    assert "mil_maml" not in config.stages["gripper_rollouts"].deps


def test_cpu_vision_meta_trains_on_the_default_extra_tasks_and_vision_paper_on_none():
    # chosen on meta_val (docs/vision.md); vision_paper shares the camera anchor but keeps
    # its meaning
    default = load_config(ROOT / "stages.yaml").stages["gripper_demos"].params
    for preset in ("vision_cpu", "vision_cpu_reseed"):
        demos = load_config(ROOT / "stages.yaml", preset).stages["gripper_demos"].params
        assert demos["extra_train_tasks"] == default["extra_train_tasks"] == 3, preset
    paper = load_config(ROOT / "stages.yaml", "vision_paper").stages["gripper_demos"].params
    assert paper["extra_train_tasks"] == 0 and paper["images"]
