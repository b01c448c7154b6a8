"""The reacher suite: how its episodes are stored (the LeRobot features shared by demos,
trials and rollouts), its tasks, its expert and its metric.

Paper appendix B: "the agent's joint orientations may not match that of the task
demonstration". A demonstrator has a body of its own: per demonstration, each joint is
reversed with probability 0.5 (the ``demonstrator`` seed stream), independently of the
task's own reversal, and the expert acts in that body. So a demo's states show the target but
its actions (``demonstrator_action``) say nothing about the agent's dynamics; a demo's
``action`` is the imitation target in the agent's own frame: the command that gives the
agent the same joint torques, ``demonstrator_action * demonstrator signs * task signs``. In
the agent's own episodes (trials, rollouts) both are the agent's command.
"""

from __future__ import annotations

import numpy as np

from env import REACHER_ID
from env.reacher import ACT_DIM, LINK_LENGTHS, MAX_EPISODE_STEPS, OBS_DIM, ReacherTask
from env.reacher_expert import ReacherExpert
from pipeline.episode_columns import (
    BASE_DOCS,
    actor_frames,
    agent_action,
    base_features,
    base_frames,
    scalar,
)
from pipeline.lerobot_io import constant_column
from pipeline.rollout import Episode
from pipeline.scene_points import ScenePoints, to_view
from pipeline.seeds import stream_rng
from pipeline.suites import Suite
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
    return {
        **base_features(
            {"dtype": "float32", "shape": (OBS_DIM,), "names": STATE_NAMES},
            {"dtype": "float32", "shape": (ACT_DIM,), "names": ["torque0", "torque1"]},
        ),
        "target_index": scalar("int64"),
        "reversed": {"dtype": "bool", "shape": (2,), "names": ["joint0", "joint1"]},
        "demonstrator_action": {"dtype": "float32", "shape": (ACT_DIM,), "names": ["t0", "t1"]},
        "demonstrator_reversed": {"dtype": "bool", "shape": (2,), "names": ["joint0", "joint1"]},
        **(extra or {}),
    }


FEATURE_DOCS = {
    **BASE_DOCS,
    "observation.state": "cos/sin of the joint angles, both target positions (fixed slot "
    "order), joint velocities, fingertip position",
    "action": "joint torques in [-1, 1] as the agent commands them (before the task's "
    "reversal); in a demonstration, the command that gives the agent the demonstrator's torques",
    "next.reward": "-|tip - target| - |a|^2 (paper eq. 5)",
    "next.success": "tip within 2 cm of the right target after this step",
    "target_index": "task fact: which target slot is right",
    "reversed": "task fact: per joint, is the action sign flipped",
    "demonstrator_action": "the command as the episode's actor gave it: in a demonstration, "
    "in the demonstrator's own body (`demonstrator_reversed`); else equal to `action`",
    "demonstrator_reversed": "per joint, was the actor's action reversed (a demonstration: "
    "the demonstrator's own body, drawn independently of the task's; else the task's)",
}


def episode_frames(
    episode: Episode, task: TaskRecord, k: int, env_task: ReacherTask | None = None, **extra
) -> dict[str, np.ndarray]:
    """One episode as per-frame arrays for ``StateDatasetWriter.add_episode``.

    ``env_task``: the task as the episode ran it (a demonstrator's body); default: the task's.
    """
    agent = ReacherTask.from_any(task.facts)
    return {
        **base_frames(episode, episode.observations, task, k),
        "target_index": constant_column(agent.target, episode.length, np.int64),
        **actor_frames(episode.actions, env_task or agent, agent),
        **extra,
    }


def demonstrator_task(facts: dict, _k: int, rng: np.random.Generator) -> ReacherTask:
    """The task's target in a demonstrator's own body: each joint reversed with probability
    0.5, independently of the task's reversal."""
    target = ReacherTask.from_any(facts).target
    return ReacherTask(target, tuple(bool(b) for b in rng.random(2) < 0.5))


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


def sample_tasks(counts: dict[str, int], seed: int) -> list[TaskRecord]:
    """``counts[split]`` fresh tasks per split, split by split, from ``seed``."""
    rng = stream_rng("tasks", seed)
    records = []
    for split in SPLITS:
        for _ in range(counts[split]):
            task = ReacherTask.sample(rng)
            task_id = len(records)
            records.append(TaskRecord(task_id, split, task.to_dict(), describe(task_id, task)))
    return records


def describe(task_id: int, task: ReacherTask) -> str:
    return f"reacher task {task_id}: {task.describe()}"


def reversal_group(facts: dict) -> str:
    flips = "".join("R" if r else "N" for r in facts["reversed"])
    return f"joints_{flips}"


SUITE = Suite(
    name="reacher",
    env_id=REACHER_ID,
    fps=FPS,
    robot_type=ROBOT_TYPE,
    max_steps=MAX_EPISODE_STEPS,
    task_from_facts=ReacherTask.from_any,
    features=reacher_features,
    feature_docs=FEATURE_DOCS,
    episode_frames=episode_frames,
    expert_policy=lambda tasks, _style_seeds: ReacherExpert().batch_policy(tasks),  # no habits
    metric="return",
    sample_task=lambda rng: ReacherTask.sample(rng).to_dict(),
    group_of=reversal_group,
    demo_task=demonstrator_task,
    agent_action=agent_action,
    scene_sketch=scene_sketch,
    group_name="reversal",
)
