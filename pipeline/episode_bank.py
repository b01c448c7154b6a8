"""A dataset's episodes as padded numpy arrays: the one reader of our episode datasets.

Meta-learning samples whole episodes (a demo to condition on, another to imitate), scoring
counts them and viewers draw them, so we read the LeRobot dataset's columns once and index
episodes directly rather than frame by frame.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.episode_images import load_episode_images, video_keys
from pipeline.lerobot_io import episode_bounds, read_columns
from pipeline.suites import get_suite
from pipeline.tasks import TaskRecord, read_tasks
from policies.contextual.episodes import PaddedEpisodes

STATE, ACTION, REWARD, SUCCESS = "observation.state", "action", "next.reward", "next.success"
DEMONSTRATOR_ACTION = "demonstrator_action"  # a suite's actions in the actor's own body
# a camera's frames as keypoints (pipeline/stages/encode_keypoints.py): policies see them
# after the state, so state-space policies read them through ``state_dims``
KEYPOINTS = "observation.keypoints"


@dataclass(kw_only=True)
class EpisodeBank(PaddedEpisodes):
    step_success: np.ndarray  # (E, T) next.success per step
    columns: dict[str, np.ndarray]  # per-episode values of the extra columns asked for
    tasks: list[TaskRecord]
    header: dict

    @property
    def num_episodes(self) -> int:
        return len(self.lengths)

    @property
    def returns(self) -> np.ndarray:
        return self.rewards.sum(axis=1)

    def tasks_in(self, split: str) -> list[TaskRecord]:
        return [t for t in self.tasks if t.split == split]


def load_episode_bank(root: Path, extra: tuple[str, ...] = (), images: bool = False) -> EpisodeBank:
    """All episodes of a wtl episode dataset. ``extra``: per-frame columns to keep per episode
    (their first frame's value, e.g. ``task_id``, ``cond_episode_index``); ``images``: decode
    the dataset's camera video into the policies' views (the suite's ``policy_view``).
    A dataset with ``observation.keypoints`` has them in ``states`` after the state."""
    root = Path(root)
    header, tasks = read_tasks(root)
    info = json.loads((root / "meta" / "info.json").read_text())
    shown = [DEMONSTRATOR_ACTION] if DEMONSTRATOR_ACTION in info["features"] else []
    keypoints = [KEYPOINTS] if KEYPOINTS in info["features"] else []
    keys = [STATE, ACTION, REWARD, SUCCESS, "episode_index", *shown, *keypoints, *extra]
    data = read_columns(root, keys)
    episode = data["episode_index"]
    starts, lengths = episode_bounds(episode)
    n = len(starts)
    horizon = int(lengths.max())
    step = np.arange(len(episode)) - starts[episode]

    def padded(values: np.ndarray) -> np.ndarray:
        out = np.zeros((n, horizon, *values.shape[1:]), dtype=values.dtype)
        out[episode, step] = values
        return out

    rewards = data[REWARD].reshape(len(episode))
    step_success = padded(data[SUCCESS].reshape(len(episode)).astype(bool))
    columns = {k: data[k].reshape(len(episode), -1)[starts].squeeze(-1) for k in extra}
    views = None
    if images:
        keys = video_keys(root)
        if not keys:
            raise ValueError(f"{root}: no camera video to load (made without images?)")
        view = get_suite(header["env_id"]).policy_view
        views = load_episode_images(root, keys[0], lengths, horizon, view)
    return EpisodeBank(
        images=views,
        demonstrator_actions=padded(data[DEMONSTRATOR_ACTION]) if shown else None,
        states=padded(np.concatenate([data[STATE], *(data[k] for k in keypoints)], axis=1)),
        actions=padded(data[ACTION]),
        rewards=padded(rewards),
        lengths=lengths,
        success=step_success.any(axis=1),
        step_success=step_success,
        columns=columns,
        tasks=tasks,
        header=header,
    )
