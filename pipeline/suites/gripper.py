"""The gripper suite: how its episodes are stored (the LeRobot features shared by demos,
trials and rollouts), its tasks, its expert, its metric and failure-analysis labels.

``observation.state`` is the env's full 25-D state (what state-space policies see); datasets
with images add ``observation.images.scene`` (the 300x220 scene camera, as video). Every
frame carries the task's facts, the episode's arrangement and the env's cumulative
``episode_facts``; every episode its failure-analysis ``outcome`` (env.gripper.outcomes).
"""

from __future__ import annotations

import numpy as np

from env import GRIPPER_ID
from env.gripper.camera import policy_view
from env.gripper.env import ACT_DIM, FRAME_SKIP, MAX_EPISODE_STEPS
from env.gripper.expert import GripperExpert
from env.gripper.objects import HELD_OUT_SETS as HELD_OUT_SETS  # re-exported: demos params
from env.gripper.objects import N_SETS as N_SETS
from env.gripper.objects import object_sets
from env.gripper.observation import (
    ACTION_NAMES,
    BUTTON_POS,
    HAND,
    IMAGE_SIZE,
    OBJECT_POS,
    STATE_DIM,
    STATE_NAMES,
)
from env.gripper.outcomes import FACT_NAMES, N_FACTS, OUTCOMES, classify
from env.gripper.scene import TABLE_INNER
from env.gripper.tasks import ARRANGEMENTS, FAMILIES, TASK_TYPES, GripperTask, task_suite
from env.observations import split_observation
from pipeline.episode_columns import BASE_DOCS, base_features, base_frames, scalar
from pipeline.lerobot_io import constant_column
from pipeline.rollout import Episode
from pipeline.scene_points import ScenePoints, to_view
from pipeline.suites import Suite
from pipeline.tasks import SPLITS, TaskRecord

FPS = round(1 / (FRAME_SKIP * 0.005))  # 10 Hz control
ROBOT_TYPE = "wtl_floating_gripper_7dof"
IMAGE_KEY = "observation.images.scene"
INFO_KEYS = ("episode_facts",)


def gripper_features(extra: dict[str, dict] | None = None, images: bool = False) -> dict:
    features = {
        **base_features(
            {"dtype": "float32", "shape": (STATE_DIM,), "names": STATE_NAMES},
            {"dtype": "float32", "shape": (ACT_DIM,), "names": ACTION_NAMES},
        ),
        "family": scalar("int64"),
        "task_type": scalar("int64"),
        "object_set": scalar("int64"),
        "demo_slot": scalar("int64"),
        "arrangement": scalar("int64"),
        "target_slot": scalar("int64"),
        "episode_facts": {"dtype": "float32", "shape": (N_FACTS,), "names": list(FACT_NAMES)},
        "outcome": scalar("int64"),
        **(extra or {}),
    }
    if images:
        height, width = IMAGE_SIZE
        features[IMAGE_KEY] = {
            "dtype": "video",
            "shape": (height, width, 3),
            "names": ["height", "width", "channels"],
        }
    return features


FEATURE_DOCS = {
    **BASE_DOCS,
    "observation.state": "gripper position, axis-angle orientation and finger opening (7); "
    "object 0 and 1 positions and axis-angles (12, slot order = the object set's order); "
    "red and blue button positions (6)",
    "action": "commanded gripper position (3), axis-angle orientation (3), finger opening "
    "in [0, 1] (1)",
    "next.reward": "1 on the step that succeeds (the episode ends there), else 0",
    "next.success": "the task's success check after this step (appendix A.3)",
    "family": f"task family: {', '.join(f'{i} = {f}' for i, f in enumerate(FAMILIES))}",
    "task_type": "1 = by side / place, 2 = by identity (appendix A.2)",
    "object_set": "the task's object set (its two objects are named in the task table)",
    "demo_slot": "the object slot (button colour) the task's demonstration acts on",
    "arrangement": "scene of this episode: "
    + ", ".join(f"{i} = {a}" for i, a in enumerate(ARRANGEMENTS)),
    "target_slot": "the object slot (button colour) that succeeds in this episode",
    "episode_facts": "cumulative facts for the failure analysis after this step "
    "(env.gripper.outcomes)",
    "outcome": f"episode outcome: {', '.join(f'{i} = {o}' for i, o in enumerate(OUTCOMES))}",
    IMAGE_KEY: "scene camera, 300x220 RGB (policies crop and resize it to 100x100)",
}


def episode_outcome(task: GripperTask, facts: np.ndarray) -> str:
    return classify(task.family, task.target(), facts)


def episode_frames(
    episode: Episode, task: TaskRecord, k: int, env_task: GripperTask | None = None, **extra
) -> dict[str, np.ndarray]:
    """One episode as per-frame arrays for a dataset writer.

    ``env_task`` is the task as the episode ran it (its arrangement); default: swapped.
    """
    n = episode.length
    if env_task is None:
        env_task = GripperTask.from_any(task.facts)
    arrangement = env_task.arrangement
    facts = episode.infos["episode_facts"]
    observations, images = split_observation(episode.observations)
    frames = {
        **base_frames(episode, observations, task, k),
        "family": constant_column(FAMILIES.index(env_task.family), n, np.int64),
        "task_type": constant_column(env_task.task_type, n, np.int64),
        "object_set": constant_column(env_task.object_set, n, np.int64),
        "demo_slot": constant_column(env_task.demo_slot, n, np.int64),
        "arrangement": constant_column(ARRANGEMENTS.index(arrangement), n, np.int64),
        "target_slot": constant_column(env_task.target().slot, n, np.int64),
        "episode_facts": facts.astype(np.float32),
        "outcome": constant_column(
            OUTCOMES.index(episode_outcome(env_task, facts[-1])), n, np.int64
        ),
        **extra,
    }
    if images is not None:
        frames[IMAGE_KEY] = images
    return frames


TABLE_CORNERS = np.array(TABLE_INNER) * [[-1, -1], [1, -1], [1, 1], [-1, 1]]


def scene_sketch(states: np.ndarray) -> dict[str, ScenePoints]:
    """Top-down view of gripper states: table corners, gripper, objects, buttons."""
    n = len(states)
    parts = [HAND, *OBJECT_POS, *BUTTON_POS]
    things = np.stack([states[:, part][:, :2] for part in parts], axis=1)
    return {
        "table": ScenePoints(
            to_view(np.broadcast_to(TABLE_CORNERS, (n, 4, 2))),
            [4] * 4,
            [(140, 100, 60)] * 4,
            ["near left", "near right", "far right", "far left"],
        ),
        "things": ScenePoints(
            to_view(things),
            [12, 35, 35, 20, 20],
            [(40, 40, 45), (230, 130, 30), (140, 60, 160), (220, 40, 30), (30, 80, 220)],
            ["gripper", "object 0", "object 1", "red button", "blue button"],
        ),
    }


def demo_task(facts: dict, k: int, _rng=None) -> GripperTask:
    """Demo 0 in the task's original layout, every later demo in a swapped one."""
    arrangement = "original" if k == 0 else "swapped"
    return GripperTask.from_any(facts).in_arrangement(arrangement)


def sample_task(rng: np.random.Generator) -> dict:
    """A fresh task on a meta-test object set (for `wtl eval` without a demos dataset)."""
    test_sets = [s.index for s in object_sets() if s.split == "meta_test"]
    family = FAMILIES[int(rng.integers(len(FAMILIES)))]
    task_type = TASK_TYPES[int(rng.integers(2))]
    object_set = test_sets[int(rng.integers(len(test_sets)))]
    return GripperTask.sample(rng, family, task_type, object_set).to_dict()


def select_tasks(set_limits: dict[str, int], extra_train_tasks: int, seed: int) -> list[TaskRecord]:
    """The task suite's tasks (env.gripper.tasks) on the first ``set_limits[split]`` object
    sets of each split, with ``extra_train_tasks`` more meta-train tasks per (set, family,
    type)."""
    for split, limit in set_limits.items():
        if limit < 0:
            raise ValueError(f"gripper_demos: {split} sets must be >= 0, got {limit}")
    if extra_train_tasks < 0:
        raise ValueError(f"gripper_demos.extra_train_tasks must be >= 0, got {extra_train_tasks}")
    sets_seen: dict[str, list[int]] = {split: [] for split in SPLITS}
    records = []
    for split, task in task_suite(seed, extra_train_tasks):
        seen = sets_seen[split]
        if task.object_set not in seen:
            if len(seen) >= set_limits[split]:
                continue
            seen.append(task.object_set)
        task_id = len(records)
        records.append(TaskRecord(task_id, split, task.to_dict(), describe(task_id, task)))
    return records


def describe(task_id: int, task: GripperTask) -> str:
    a, b = task.objects()
    return f"gripper task {task_id} ({a}, {b}): {task.describe()}"


SUITE = Suite(
    name="gripper",
    env_id=GRIPPER_ID,
    fps=FPS,
    robot_type=ROBOT_TYPE,
    max_steps=MAX_EPISODE_STEPS,
    task_from_facts=GripperTask.from_any,
    features=gripper_features,
    feature_docs=FEATURE_DOCS,
    episode_frames=episode_frames,
    expert_policy=lambda tasks, style_seeds: GripperExpert().batch_policy(tasks, style_seeds),
    metric="success_rate",
    sample_task=sample_task,
    group_of=lambda facts: str(facts["family"]),
    demo_task=demo_task,
    info_keys=INFO_KEYS,
    scene_sketch=scene_sketch,
    outcome_labels=OUTCOMES,
    group_name="family",
    policy_view=policy_view,
)
