"""The columns every episode dataset has, whatever the env: shared by the suites' data modules."""

from __future__ import annotations

import numpy as np

from pipeline.lerobot_io import constant_column
from pipeline.rollout import Episode
from pipeline.tasks import SPLITS, TaskRecord


def scalar(dtype: str) -> dict:
    """A one-value-per-frame LeRobot feature."""
    return {"dtype": dtype, "shape": (1,), "names": None}


def base_features(state: dict, action: dict) -> dict[str, dict]:
    return {
        "observation.state": state,
        "action": action,
        "next.reward": scalar("float32"),
        "next.done": scalar("bool"),
        "next.success": scalar("bool"),
        "task_id": scalar("int64"),
        "split": scalar("int64"),
        "episode_in_task": scalar("int64"),
    }


BASE_DOCS = {
    "next.done": "last step of the episode",
    "task_id": "meta-learning task id (see meta/wtl_tasks.json)",
    "split": f"task split: {', '.join(f'{i} = {s}' for i, s in enumerate(SPLITS))}",
    "episode_in_task": "k-th episode of this task in this dataset",
}


def base_frames(
    episode: Episode, states: np.ndarray, task: TaskRecord, k: int
) -> dict[str, np.ndarray]:
    n = episode.length
    return {
        "observation.state": states.astype(np.float32),
        "action": episode.actions.astype(np.float32),
        "next.reward": episode.rewards.astype(np.float32)[:, None],
        "next.done": episode.dones[:, None],
        "next.success": episode.successes[:, None],
        "task_id": constant_column(task.task_id, n, np.int64),
        "split": constant_column(SPLITS.index(task.split), n, np.int64),
        "episode_in_task": constant_column(k, n, np.int64),
    }


def agent_action(actions: np.ndarray, actor, agent) -> np.ndarray:
    """The agent's command for what ``actor`` commanded with ``actions``, where an actor may
    have a body of its own (per action dimension a sign: the reacher's joints, Meta-World's
    hand axes); the signs are their own inverse."""
    return actions * actor.action_signs * agent.action_signs


def actor_frames(actions: np.ndarray, actor, agent) -> dict[str, np.ndarray]:
    """The columns of a suite whose demonstrators have a body of their own (paper appendix
    B): ``action`` in the agent's frame and the task's ``reversed``; ``demonstrator_action``
    and ``demonstrator_reversed`` as the episode's actor commanded and was (in the agent's
    own episodes, the agent)."""
    n = len(actions)
    return {
        "action": agent_action(actions, actor, agent).astype(np.float32),
        "reversed": np.tile(np.asarray(agent.reversed, dtype=bool), (n, 1)),
        "demonstrator_action": actions.astype(np.float32),
        "demonstrator_reversed": np.tile(np.asarray(actor.reversed, dtype=bool), (n, 1)),
    }
