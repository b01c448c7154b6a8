"""The reacher env: gymnasium conformance, reward, reversal, the expert."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import env  # noqa: F401
from env.reacher import MAX_EPISODE_STEPS, ReacherEnv, ReacherTask
from env.reacher_expert import ReacherExpert


def test_check_env_passes():
    check_env(gym.make("wtl/Reacher-v0").unwrapped, skip_render_check=True)


def test_registered_with_time_limit():
    e = gym.make("wtl/Reacher-v0")
    e.reset(seed=0)
    for step in range(1, MAX_EPISODE_STEPS + 1):
        *_, terminated, truncated, _ = e.step(e.action_space.sample())
        assert not terminated and truncated == (step == MAX_EPISODE_STEPS)


def test_reward_is_minus_distance_minus_action_squared():
    e = ReacherEnv(task=ReacherTask(1, (False, False)))
    obs, _ = e.reset(seed=3)
    action = np.array([0.3, -0.7])
    obs, reward, *_ = e.step(action)
    tip, target = obs[10:12], obs[6:8]  # task target slot 1
    expected = -np.linalg.norm(tip - target) - action @ action
    assert reward == pytest.approx(expected, abs=1e-9)


def test_observation_does_not_reveal_the_task():
    seed = 11
    observations = []
    for task in [ReacherTask(0, (False, False)), ReacherTask(1, (True, True))]:
        obs, _ = ReacherEnv(task=task).reset(seed=seed)
        observations.append(obs)
    np.testing.assert_array_equal(observations[0], observations[1])


def test_reversal_flips_joint_motion():
    motions = []
    for reversed_ in [(False, False), (True, False), (False, True)]:
        e = ReacherEnv(task=ReacherTask(0, reversed_))
        e.reset(seed=5)
        start = e.data.qpos.copy()
        for _ in range(5):
            e.step(np.array([0.5, 0.5]))
        motions.append(e.data.qpos - start)
    normal, flip0, flip1 = motions
    assert np.sign(flip0[0]) == -np.sign(normal[0]) and np.sign(flip0[1]) == np.sign(normal[1])
    assert np.sign(flip1[1]) == -np.sign(normal[1]) and np.sign(flip1[0]) == np.sign(normal[0])


def test_task_persists_across_resets_and_targets_change():
    e = ReacherEnv()
    task = ReacherTask(1, (True, False))
    obs_a, info = e.reset(seed=1, options={"task": task})
    obs_b, info_b = e.reset(seed=2)
    assert e.task == task and info_b["task"] == task.to_dict()
    assert not np.allclose(obs_a[4:8], obs_b[4:8])


def test_bad_task_is_a_clear_error():
    with pytest.raises(ValueError, match="target must be 0/1"):
        ReacherEnv().reset(options={"task": {"target": 2, "reversed": [True, False]}})


def _mean_return(policy, n=40):
    rng = np.random.default_rng(0)
    returns, successes = [], []
    e = ReacherEnv()
    for i in range(n):
        task = ReacherTask.sample(rng)
        obs, _ = e.reset(seed=i, options={"task": task})
        total = 0.0
        for _ in range(MAX_EPISODE_STEPS):
            obs, reward, _, _, info = e.step(policy(obs, task))
            total += reward
        returns.append(total)
        successes.append(info["is_success"])
    return np.mean(returns), np.mean(successes)


def test_expert_beats_random_by_a_wide_margin():
    expert = ReacherExpert()
    rng = np.random.default_rng(1)
    expert_return, expert_success = _mean_return(lambda o, t: expert.act_task(o, t))
    random_return, _ = _mean_return(lambda o, t: rng.uniform(-1, 1, 2))
    assert expert_success >= 0.95
    assert expert_return > -6 and random_return < -35
    assert expert_return - random_return > 30


def test_expert_ignoring_reversal_fails():
    expert = ReacherExpert()
    naive_return, naive_success = _mean_return(lambda o, t: expert.act(o, t.target, np.ones(2)))
    assert naive_success < 0.5  # reversal matters: it is what a trial has to reveal
