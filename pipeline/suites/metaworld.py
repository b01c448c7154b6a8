"""The Meta-World suite: Meta-World's benchmark tasks (ML10, or ML1's goal variation of one
environment) with the goal hidden and, per task, hand axes of the agent's own.

Tasks and splits are Meta-World's: its benchmark's train tasks are meta-train (their last
``val_goals`` goals per environment are meta_val, which Meta-World does not have) and its
test tasks meta-test. A demonstrator has a hand of its own (each axis reversed with
probability 0.5, independently of the task's), as the reacher's demonstrator has a body of its
own: a demonstration shows the goal and the motion, and only a trial shows the agent's axes.
``action`` is the imitation target in the agent's frame, ``demonstrator_action`` the command
as the actor gave it (the reacher suite's convention).
"""

from __future__ import annotations

import numpy as np

from env.metaworld import (
    ACT_DIM,
    MAX_EPISODE_STEPS,
    METAWORLD_ENV,
    OBS_DIM,
    MetaWorldExpert,
    MetaWorldTask,
    benchmark_tasks,
    draw_axes,
    goal_of,
)
from pipeline.episode_columns import (
    BASE_DOCS,
    actor_frames,
    agent_action,
    base_features,
    base_frames,
)
from pipeline.rollout import Episode
from pipeline.seeds import stream_rng
from pipeline.suites import Suite
from pipeline.tasks import SPLITS, TaskRecord

FPS = 80  # Meta-World's control rate (frame_skip 5 x 2.5 ms)
ROBOT_TYPE = "wtl_metaworld_sawyer"
STATE_NAMES = [
    *(f"hand_{a}" for a in "xyz"),
    "gripper_distance",
    *(f"obj1_{a}" for a in ("x", "y", "z", "qw", "qx", "qy", "qz")),
    *(f"obj2_{a}" for a in ("x", "y", "z", "qw", "qx", "qy", "qz")),
    *(f"prev_{i}" for i in range(18)),
    *(f"goal_{a}" for a in "xyz"),  # zeros: the goal is hidden
]
AXES = {"dtype": "bool", "shape": (3,), "names": ["x", "y", "z"]}
ACTION = {"dtype": "float32", "shape": (ACT_DIM,), "names": ["dx", "dy", "dz", "grip"]}


def metaworld_features(extra: dict[str, dict] | None = None, images: bool = False) -> dict:
    if images:
        raise ValueError("the Meta-World datasets have no images")
    return {
        **base_features({"dtype": "float32", "shape": (OBS_DIM,), "names": STATE_NAMES}, ACTION),
        "reversed": AXES,
        "demonstrator_action": ACTION,
        "demonstrator_reversed": AXES,
        **(extra or {}),
    }


FEATURE_DOCS = {
    **BASE_DOCS,
    "observation.state": "Meta-World's 39-D observation: hand, gripper, two objects' poses, "
    "the previous frame's 18, the goal (zeros: hidden, as in its meta-learning benchmarks)",
    "action": "hand motion xyz and gripper in [-1, 1] as the agent commands them (before the "
    "task's axis reversal); in a demonstration, the agent's command for the same motion",
    "next.reward": "1 on Meta-World's success (the episode then ends), else 0",
    "next.success": "Meta-World's info['success'] after this step",
    "reversed": "task fact: per hand axis, is the agent's command reversed",
    "demonstrator_action": "the command as the episode's actor gave it: in a demonstration, "
    "through the demonstrator's own hand (`demonstrator_reversed`); else equal to `action`",
    "demonstrator_reversed": "per hand axis, was the actor's command reversed",
}


def episode_frames(
    episode: Episode, task: TaskRecord, k: int, env_task: MetaWorldTask | None = None, **extra
) -> dict[str, np.ndarray]:
    """One episode as per-frame arrays; ``env_task``: the task as the episode ran it (a
    demonstrator's hand), default the task's."""
    agent = MetaWorldTask.from_any(task.facts)
    return {
        **base_frames(episode, episode.observations, task, k),
        **actor_frames(episode.actions, env_task or agent, agent),
        **extra,
    }


def demonstrator_task(facts: dict, _k: int, rng: np.random.Generator) -> MetaWorldTask:
    """The task in a demonstrator's own hand: each axis reversed with probability 0.5,
    independently of the task's."""
    return MetaWorldTask.from_any(facts).with_reversed(draw_axes(rng))


def sample_tasks(
    benchmark: str, benchmark_seed: int, goals: dict[str, int], seed: int, hands: int = 1
) -> list[TaskRecord]:
    """Meta-World's split of ``benchmark`` (its ``benchmark_seed``): per environment the first
    ``goals["meta_train"]`` train goals, the last ``goals["meta_val"]`` as meta_val, and the
    first ``goals["meta_test"]`` test goals; each goal is ``hands`` tasks, each with its own
    hand axes from the ``tasks`` stream (ML1 has 50 train goals: with 8 hands per goal its
    meta-train tasks are many enough to learn how a trial reveals the axes)."""
    split = benchmark_tasks(benchmark, benchmark_seed)
    rng = stream_rng("tasks", seed)
    chosen: list[tuple[str, str, np.ndarray]] = []
    for name in dict.fromkeys(n for n, _ in split["train"]):
        vecs = [v for n, v in split["train"] if n == name]
        if goals["meta_train"] + goals["meta_val"] > len(vecs):
            raise ValueError(f"{benchmark} {name}: {len(vecs)} train goals, asked for more")
        chosen += [("meta_train", name, v) for v in vecs[: goals["meta_train"]]]
        chosen += [("meta_val", name, v) for v in vecs[len(vecs) - goals["meta_val"] :]]
    for name in dict.fromkeys(n for n, _ in split["test"]):
        vecs = [v for n, v in split["test"] if n == name]
        chosen += [("meta_test", name, v) for v in vecs[: goals["meta_test"]]]
    chosen.sort(key=lambda c: SPLITS.index(c[0]))  # splits in order, as the datasets keep them
    records = []
    for split_name, name, vec in chosen:
        goal = tuple(goal_of(name, vec))
        for _ in range(hands):
            task = MetaWorldTask(name, tuple(vec), goal, draw_axes(rng))
            task_id = len(records)
            records.append(TaskRecord(task_id, split_name, task.to_dict(), describe(task_id, task)))
    return records


def describe(task_id: int, task: MetaWorldTask) -> str:
    return f"metaworld task {task_id}: {task.describe()}"


SUITE = Suite(
    name="metaworld",
    env_id=METAWORLD_ENV,
    fps=FPS,
    robot_type=ROBOT_TYPE,
    max_steps=MAX_EPISODE_STEPS,
    task_from_facts=MetaWorldTask.from_any,
    features=metaworld_features,
    feature_docs=FEATURE_DOCS,
    episode_frames=episode_frames,
    expert_policy=lambda tasks, _style_seeds: MetaWorldExpert().batch_policy(tasks),
    metric="success_rate",
    sample_task=lambda rng: MetaWorldTask.draw(rng).to_dict(),
    group_of=lambda facts: str(facts["env_name"]),
    demo_task=demonstrator_task,
    agent_action=agent_action,
    group_name="env",
)
