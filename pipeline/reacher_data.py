"""How reacher episodes are stored: the LeRobot features shared by demos, trials and rollouts."""

from __future__ import annotations

import numpy as np

from env.reacher import ACT_DIM, LINK_LENGTHS, OBS_DIM
from pipeline.episode_columns import BASE_DOCS, base_features, base_frames, scalar
from pipeline.lerobot_io import constant_column
from pipeline.rollout import Episode
from pipeline.scene_points import ScenePoints, to_view
from pipeline.tasks import TaskRecord

FPS = 50  # the env's control rate (frame_skip 2 x 0.01 s)
ROBOT_TYPE = "wtl_reacher_2dof"
STATE_NAMES = [
    "cos_q0",
    "cos_q1",
    "sin_q0",
    "sin_q1",
    "target0_x",
    "target0_y",
    "target1_x",
    "target1_y",
    "qvel0",
    "qvel1",
    "tip_x",
    "tip_y",
]


def reacher_features(extra: dict[str, dict] | None = None, images: bool = False) -> dict:
    if images:
        raise ValueError("the reacher datasets have no images")
    return {
        **base_features(
            {"dtype": "float32", "shape": (OBS_DIM,), "names": STATE_NAMES},
            {"dtype": "float32", "shape": (ACT_DIM,), "names": ["torque0", "torque1"]},
        ),
        "target_index": scalar("int64"),
        "reversed": {"dtype": "bool", "shape": (2,), "names": ["joint0", "joint1"]},
        **(extra or {}),
    }


FEATURE_DOCS = {
    **BASE_DOCS,
    "observation.state": "cos/sin of the joint angles, both target positions (fixed slot "
    "order), joint velocities, fingertip position",
    "action": "joint torques in [-1, 1] as the agent commands them (before the task's reversal)",
    "next.reward": "-|tip - target| - |a|^2 (paper eq. 5)",
    "next.success": "tip within 2 cm of the right target after this step",
    "target_index": "task fact: which target slot is right",
    "reversed": "task fact: per joint, is the action sign flipped",
}


def episode_frames(
    episode: Episode, task: TaskRecord, k: int, env_task=None, **extra
) -> dict[str, np.ndarray]:
    """One episode as per-frame arrays for ``StateDatasetWriter.add_episode``.

    ``env_task`` is unused: a reacher episode runs its task as recorded."""
    n = episode.length
    return {
        **base_frames(episode, episode.observations, task, k),
        "target_index": constant_column(task.facts["target"], n, np.int64),
        "reversed": np.tile(np.asarray(task.facts["reversed"], dtype=bool), (n, 1)),
        **extra,
    }


def scene_sketch(states: np.ndarray) -> dict[str, ScenePoints]:
    """Top-down view of reacher states: the arm (base, elbow, tip) and the two targets."""
    n = len(states)
    elbow = LINK_LENGTHS[0] * np.stack([states[:, 0], states[:, 2]], axis=-1)
    arm = np.stack([np.zeros((n, 2)), elbow, states[:, 10:12]], axis=1)
    targets = states[:, 4:8].reshape(n, 2, 2)
    return {
        "arm": ScenePoints(
            to_view(arm),
            [8, 6, 10],
            [(60, 60, 70), (0, 100, 150), (0, 200, 150)],
            ["base", "elbow", "tip"],
        ),
        "targets": ScenePoints(
            to_view(targets), [12, 12], [(230, 50, 50), (50, 80, 230)], ["target 0", "target 1"]
        ),
    }
