"""Batched rollouts step only live episodes, and what they record is what the env does."""

import gymnasium as gym
import numpy as np

import env  # noqa: F401  (registers the wtl/ envs)
from env.gripper.expert import GripperExpert
from env.gripper.tasks import ARRANGEMENTS, task_suite
from pipeline.rollout import make_vector_env, rollout


def test_ended_episodes_are_not_stepped_and_episodes_replay_exactly():
    tasks = [t.in_arrangement(a) for _, t in task_suite(0)[:3] for a in ARRANGEMENTS]
    seeds = [11 + i for i in range(len(tasks))]
    envs = make_vector_env("wtl/Gripper-v0", len(tasks))
    calls = [0] * len(tasks)
    for i, sub in enumerate(envs.envs):  # count each sub-env's steps
        step = sub.step

        def counted(action, i=i, step=step):
            calls[i] += 1
            return step(action)

        sub.step = counted
    expert = GripperExpert(0).batch_policy(tasks)
    episodes = rollout(envs, expert, tasks, seeds, 50, info_keys=("episode_facts",))
    lengths = [e.length for e in episodes]
    assert calls == lengths
    assert min(lengths) < 50 and any(e.terminated for e in episodes)  # some ended early
    # the recorded episode is the env's: replayed alone, the same actions give the same steps
    for task, seed, episode in zip(tasks, seeds, episodes, strict=True):
        single = gym.make("wtl/Gripper-v0")
        single.set_wrapper_attr("task", task)
        obs, _ = single.reset(seed=seed)
        for t in range(episode.length):
            np.testing.assert_array_equal(obs, episode.observations[t])
            obs, reward, terminated, _, info = single.step(episode.actions[t])
            assert reward == episode.rewards[t]
            assert bool(info["is_success"]) == episode.successes[t]
        assert terminated == episode.terminated
        single.close()
    envs.close()
