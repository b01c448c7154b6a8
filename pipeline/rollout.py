"""Batched rollouts on gymnasium vector envs.

One call runs N episodes side by side: one ``envs.step`` and one policy call per time step for
the whole batch. Each sub-env gets its task through ``set_attr`` (envs keep their task across
resets unless told otherwise) and its own reset seed. Episodes that end early (terminated or
truncated) stop recording; the batch goes on until every episode has ended.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

# act(observations (N, obs_dim), step) -> actions (N, act_dim)
ActFn = Callable[[np.ndarray, int], np.ndarray]


@dataclass
class Episode:
    observations: np.ndarray  # (T, obs_dim): the state each action was taken in
    actions: np.ndarray  # (T, act_dim)
    rewards: np.ndarray  # (T,)
    successes: np.ndarray  # (T,) info["is_success"] after each step
    terminated: bool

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
) -> list[Episode]:
    """Run one episode per sub-env of ``envs`` (a gymnasium VectorEnv) with ``act``."""
    n = envs.num_envs
    if len(tasks) != n or len(seeds) != n:
        raise ValueError(f"need {n} tasks and seeds, got {len(tasks)} and {len(seeds)}")
    envs.set_attr("task", list(tasks))
    obs, _ = envs.reset(seed=[int(s) for s in seeds])
    observations, actions, rewards, successes = [], [], [], []
    alive = np.ones(n, dtype=bool)
    length = np.full(n, max_steps)
    terminated_any = np.zeros(n, dtype=bool)
    for t in range(max_steps):
        action = np.asarray(act(obs, t), dtype=np.float64)
        observations.append(obs)
        actions.append(action)
        obs, reward, terminated, truncated, info = envs.step(action)
        rewards.append(reward)
        successes.append(np.asarray(info.get("is_success", np.zeros(n, dtype=bool)), dtype=bool))
        ended = alive & (terminated | truncated)
        length[ended] = t + 1
        terminated_any |= ended & terminated
        alive &= ~ended
        if not alive.any():
            break
    stacked = [np.stack(x, axis=1) for x in (observations, actions, rewards, successes)]
    episodes = []
    for i in range(n):
        steps = int(length[i])
        episodes.append(
            Episode(
                observations=stacked[0][i, :steps],
                actions=stacked[1][i, :steps],
                rewards=stacked[2][i, :steps],
                successes=stacked[3][i, :steps],
                terminated=bool(terminated_any[i]),
            )
        )
    return episodes


def make_vector_env(env_id: str, num_envs: int, **kwargs):
    import gymnasium as gym

    import env  # noqa: F401  (registers the wtl/ envs)

    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="sync", **kwargs)


def episode_seed(*keys: int) -> int:
    """A reset seed that depends only on ``keys`` (stage seed, task id, episode number...)."""
    return int(np.random.SeedSequence(list(keys)).generate_state(1)[0])


def rollout_in_batches(
    envs,
    make_act: Callable[[np.ndarray], ActFn],
    tasks: Sequence[Any],
    seeds: Sequence[int],
    max_steps: int,
    on_batch: Callable[[int], None] | None = None,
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
            envs, act, [tasks[i] for i in padded], [seeds[i] for i in padded], max_steps
        )
        episodes.extend(batch[: len(index)])
        if on_batch is not None:
            on_batch(len(index))
    return episodes
