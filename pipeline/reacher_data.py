"""How reacher episodes are stored: the LeRobot features shared by demos, trials and rollouts."""

from __future__ import annotations

import numpy as np

from env.reacher import ACT_DIM, OBS_DIM
from pipeline.lerobot_io import constant_column
from pipeline.rollout import Episode
from pipeline.tasks import SPLITS, TaskRecord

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

    def scalar(dtype: str) -> dict:
        return {"dtype": dtype, "shape": (1,), "names": None}

    return {
        "observation.state": {"dtype": "float32", "shape": (OBS_DIM,), "names": STATE_NAMES},
        "action": {"dtype": "float32", "shape": (ACT_DIM,), "names": ["torque0", "torque1"]},
        "next.reward": scalar("float32"),
        "next.done": scalar("bool"),
        "next.success": scalar("bool"),
        "task_id": scalar("int64"),
        "split": scalar("int64"),
        "target_index": scalar("int64"),
        "reversed": {"dtype": "bool", "shape": (2,), "names": ["joint0", "joint1"]},
        "episode_in_task": scalar("int64"),
        **(extra or {}),
    }


FEATURE_DOCS = {
    "observation.state": "cos/sin of the joint angles, both target positions (fixed slot "
    "order), joint velocities, fingertip position",
    "action": "joint torques in [-1, 1] as the agent commands them (before the task's reversal)",
    "next.reward": "-|tip - target| - |a|^2 (paper eq. 5)",
    "next.done": "last step of the episode",
    "next.success": "tip within 2 cm of the right target after this step",
    "task_id": "meta-learning task id (see meta/wtl_tasks.json)",
    "split": f"task split: {', '.join(f'{i} = {s}' for i, s in enumerate(SPLITS))}",
    "target_index": "task fact: which target slot is right",
    "reversed": "task fact: per joint, is the action sign flipped",
    "episode_in_task": "k-th episode of this task in this dataset",
}


def episode_frames(
    episode: Episode, task: TaskRecord, k: int, env_task=None, **extra
) -> dict[str, np.ndarray]:
    """One episode as per-frame arrays for ``StateDatasetWriter.add_episode``.

    ``env_task`` is unused: a reacher episode runs its task as recorded."""
    n = episode.length
    frames = {
        "observation.state": episode.observations.astype(np.float32),
        "action": episode.actions.astype(np.float32),
        "next.reward": episode.rewards.astype(np.float32)[:, None],
        "next.done": episode.dones[:, None],
        "next.success": episode.successes[:, None],
        "task_id": constant_column(task.task_id, n, np.int64),
        "split": constant_column(SPLITS.index(task.split), n, np.int64),
        "target_index": constant_column(task.facts["target"], n, np.int64),
        "reversed": np.tile(np.asarray(task.facts["reversed"], dtype=bool), (n, 1)),
        "episode_in_task": constant_column(k, n, np.int64),
    }
    for key, value in extra.items():
        frames[key] = value
    return frames
