"""A dataset's episodes as padded numpy arrays, for meta-batch sampling and conditioning.

Meta-learning samples whole episodes (a demo to condition on, another to imitate), so we read
the LeRobot dataset's columns once and index episodes directly rather than frame by frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.episode_images import load_episode_images, video_keys
from pipeline.lerobot_io import read_columns
from pipeline.tasks import TaskRecord, read_tasks

STATE, ACTION, REWARD, SUCCESS = "observation.state", "action", "next.reward", "next.success"


@dataclass
class EpisodeBank:
    states: np.ndarray  # (E, T, S) float32, zero-padded after each episode's length
    actions: np.ndarray  # (E, T, A)
    rewards: np.ndarray  # (E, T)
    lengths: np.ndarray  # (E,)
    success: np.ndarray  # (E,) any step succeeded
    columns: dict[str, np.ndarray]  # per-episode values of the extra columns asked for
    tasks: list[TaskRecord]
    header: dict
    images: np.ndarray | None = None  # (E, T, 3, 100, 100) uint8 camera views, if loaded

    @property
    def num_episodes(self) -> int:
        return len(self.lengths)

    @property
    def returns(self) -> np.ndarray:
        return self.rewards.sum(axis=1)

    def select(self, episodes: np.ndarray) -> dict[str, np.ndarray]:
        return {
            "states": self.states[episodes],
            "actions": self.actions[episodes],
            "rewards": self.rewards[episodes],
            "lengths": self.lengths[episodes],
            "success": self.success[episodes],
            "images": None if self.images is None else self.images[episodes],
        }

    def tasks_in(self, split: str) -> list[TaskRecord]:
        return [t for t in self.tasks if t.split == split]


def load_episode_bank(root: Path, extra: tuple[str, ...] = (), images: bool = False) -> EpisodeBank:
    """All episodes of a wtl episode dataset. ``extra``: per-frame columns to keep per episode
    (their first frame's value, e.g. ``task_id``, ``cond_episode_index``); ``images``: decode
    the dataset's camera video into policy views (pipeline.episode_images)."""
    root = Path(root)
    header, tasks = read_tasks(root)
    keys = [STATE, ACTION, REWARD, SUCCESS, "episode_index", *extra]
    data = read_columns(root, keys)
    episode = data["episode_index"]
    n = int(episode.max()) + 1
    starts = np.searchsorted(episode, np.arange(n))
    lengths = np.diff(np.append(starts, len(episode)))
    horizon = int(lengths.max())
    step = np.arange(len(episode)) - starts[episode]

    def padded(values: np.ndarray) -> np.ndarray:
        out = np.zeros((n, horizon, *values.shape[1:]), dtype=values.dtype)
        out[episode, step] = values
        return out

    rewards = data[REWARD].reshape(len(episode))
    success = np.zeros(n, dtype=bool)
    np.logical_or.at(success, episode, data[SUCCESS].reshape(len(episode)))
    columns = {k: data[k].reshape(len(episode), -1)[starts].squeeze(-1) for k in extra}
    views = None
    if images:
        keys = video_keys(root)
        if not keys:
            raise ValueError(f"{root}: no camera video to load (made without images?)")
        views = load_episode_images(root, keys[0], lengths, horizon)
    return EpisodeBank(
        images=views,
        states=padded(data[STATE]),
        actions=padded(data[ACTION]),
        rewards=padded(rewards),
        lengths=lengths,
        success=success,
        columns=columns,
        tasks=tasks,
        header=header,
    )
