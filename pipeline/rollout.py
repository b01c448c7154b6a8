"""Batched rollouts on gymnasium vector envs.

One call runs N episodes side by side: one policy call per time step for the whole batch, and
one step of each sub-env whose episode is still running. Each sub-env gets its task through
``set_attr`` (envs keep their task across resets unless told otherwise) and its own reset
seed. Episodes that end early (terminated or truncated) stop recording; the batch goes on
until every episode has ended.

Observations may be arrays or dicts of arrays (image observations); ``info_keys`` names
per-step ``info`` entries to keep (e.g. the gripper's ``episode_facts``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

# act(observations (N, obs_dim), step) -> actions (N, act_dim)
ActFn = Callable[[np.ndarray, int], np.ndarray]


@dataclass
class Episode:
    observations: np.ndarray | dict[str, np.ndarray]  # (T, ...): what each action was taken on
    actions: np.ndarray  # (T, act_dim)
    rewards: np.ndarray  # (T,)
    successes: np.ndarray  # (T,) info["is_success"] after each step
    terminated: bool
    infos: dict[str, np.ndarray] = field(default_factory=dict)  # (T, ...) per kept info key

    @property
    def length(self) -> int:
        return len(self.actions)

    @property
    def ret(self) -> float:
        return float(self.rewards.sum())

    @property
    def success(self) -> bool:
        return bool(self.successes.any())

    @property
    def dones(self) -> np.ndarray:
        done = np.zeros(self.length, dtype=bool)
        done[-1] = True
        return done


def rollout(
    envs,
    act: ActFn,
    tasks: Sequence[Any],
    seeds: Sequence[int],
    max_steps: int,
    info_keys: Sequence[str] = (),
) -> list[Episode]:
    """Run one episode per sub-env of ``envs`` (a gymnasium SyncVectorEnv) with ``act``.

    Only live episodes are stepped: the vector env's own ``step`` would step (and autoreset)
    every sub-env until the longest episode ends. The policy still sees the whole batch (an
    ended episode's last observation), so its batch, and with it every action, is the same
    as when every sub-env was stepped.
    """
    from gymnasium.vector.utils import concatenate, create_empty_array

    n = envs.num_envs
    if len(tasks) != n or len(seeds) != n:
        raise ValueError(f"need {n} tasks and seeds, got {len(tasks)} and {len(seeds)}")
    envs.set_attr("task", list(tasks))
    obs, _ = envs.reset(seed=[int(s) for s in seeds])
    space = envs.single_observation_space
    env_obs = [_row(obs, i) for i in range(n)]
    observations, actions, rewards, successes = [], [], [], []
    infos: dict[str, list] = {key: [] for key in info_keys}
    last_info: list[dict] = [{} for _ in range(n)]
    alive = np.ones(n, dtype=bool)
    length = np.full(n, max_steps)
    terminated_any = np.zeros(n, dtype=bool)
    for t in range(max_steps):
        action = np.asarray(act(obs, t), dtype=np.float64)
        observations.append(obs)
        actions.append(action)
        reward = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        live = np.flatnonzero(alive)
        for i in live:
            env_obs[i], reward[i], terminated[i], truncated[i], last_info[i] = envs.envs[i].step(
                action[i]
            )
        obs = concatenate(space, env_obs, create_empty_array(space, n))
        rewards.append(reward)
        successes.append(np.array([bool(i.get("is_success", False)) for i in last_info]))
        for key in info_keys:
            missing = [i for i in live if key not in last_info[i]]
            if missing:
                have = sorted(last_info[missing[0]])
                raise KeyError(f"rollout: the env's info has no {key!r} (has {have})")
            infos[key].append(np.stack([np.asarray(i[key]) for i in last_info]))
        ended = alive & (terminated | truncated)
        length[ended] = t + 1
        terminated_any |= ended & terminated
        alive &= ~ended
        if not alive.any():
            break
    obs_batch = _stack(observations)
    stacked = [np.stack(x, axis=1) for x in (actions, rewards, successes)]
    info_batch = {key: np.stack(values, axis=1) for key, values in infos.items()}
    episodes = []
    for i in range(n):
        steps = int(length[i])
        episodes.append(
            Episode(
                observations=_take(obs_batch, i, steps),
                actions=stacked[0][i, :steps],
                rewards=stacked[1][i, :steps],
                successes=stacked[2][i, :steps],
                terminated=bool(terminated_any[i]),
                infos={key: values[i, :steps] for key, values in info_batch.items()},
            )
        )
    return episodes


def _stack(observations: list) -> np.ndarray | dict[str, np.ndarray]:
    """(N, T, ...) from T batched observations (arrays, or dicts of arrays)."""
    if isinstance(observations[0], dict):
        return {k: np.stack([o[k] for o in observations], axis=1) for k in observations[0]}
    return np.stack(observations, axis=1)


def _row(batch, i: int):
    """Sub-env ``i``'s observation in a batched one (an array, or a dict of arrays)."""
    if isinstance(batch, dict):
        return {k: v[i] for k, v in batch.items()}
    return batch[i]


def _take(batch, i: int, steps: int):
    if isinstance(batch, dict):
        return {k: v[i, :steps] for k, v in batch.items()}
    return batch[i, :steps]


def make_vector_env(env_id: str, num_envs: int, **kwargs):
    import gymnasium as gym

    import env  # noqa: F401  (registers the wtl/ envs)

    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="sync", **kwargs)


def image_observations(images: bool) -> dict[str, str]:
    """make_vector_env kwargs for camera observations (pixels + the state beside them)."""
    return {"obs_type": "pixels_agent_pos"} if images else {}


def rollout_in_batches(
    envs,
    make_act: Callable[[np.ndarray], ActFn],
    tasks: Sequence[Any],
    seeds: Sequence[int],
    max_steps: int,
    on_batch: Callable[[int], None] | None = None,
    info_keys: Sequence[str] = (),
) -> list[Episode]:
    """One episode per (task, seed), ``envs.num_envs`` at a time.

    ``make_act(indices)`` gets the indices (into ``tasks``) of the episodes of one batch and
    returns the batch's policy (padded slots, when the last batch is short, repeat the first
    episode and are dropped).
    """
    n, width = len(tasks), envs.num_envs
    episodes: list[Episode] = []
    for start in range(0, n, width):
        index = np.arange(start, min(start + width, n))
        padded = np.concatenate([index, np.full(width - len(index), index[0])])
        act = make_act(padded)
        batch = rollout(
            envs,
            act,
            [tasks[i] for i in padded],
            [seeds[i] for i in padded],
            max_steps,
            info_keys,
        )
        episodes.extend(batch[: len(index)])
        if on_batch is not None:
            on_batch(len(index))
    return episodes
