"""Scripted expert for the reacher: knows the task (target and reversals) and reaches.

Parse the observation, solve the arm's inverse kinematics for the right target (a fixed elbow
branch), and track
that joint configuration with a PD controller; then undo the task's reversal so the torque
that reaches the joint is the intended one. Works on one observation or a batch.
"""

from __future__ import annotations

import numpy as np

from env.reacher import LINK_LENGTHS, ReacherTask


def _parse_obs(obs: np.ndarray) -> dict[str, np.ndarray]:
    return {
        "q": np.arctan2(obs[..., 2:4], obs[..., 0:2]),
        "targets": obs[..., 4:8].reshape(*obs.shape[:-1], 2, 2),
        "qvel": obs[..., 8:10],
    }


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def inverse_kinematics(goal: np.ndarray, elbow_sign: np.ndarray | float = 1.0) -> np.ndarray:
    """Joint angles putting the tip at ``goal``, on the elbow branch of ``elbow_sign``."""
    l1, l2 = LINK_LENGTHS
    r2 = np.sum(goal**2, axis=-1)
    cos_elbow = np.clip((r2 - l1**2 - l2**2) / (2 * l1 * l2), -1.0, 1.0)
    elbow = np.arccos(cos_elbow) * elbow_sign
    shoulder = np.arctan2(goal[..., 1], goal[..., 0]) - np.arctan2(
        l2 * np.sin(elbow), l1 + l2 * np.cos(elbow)
    )
    return np.stack([shoulder, elbow], axis=-1)


class ReacherExpert:
    """PD tracking of the IK solution. ``act(obs)`` for one env, or batched obs and tasks."""

    def __init__(self, kp: float = 0.25, kd: float = 0.05, noise: float = 0.0, rng=None):
        self.kp, self.kd, self.noise = kp, kd, noise
        self.rng = rng if rng is not None else np.random.default_rng()

    def act(self, obs: np.ndarray, target: np.ndarray | int, signs: np.ndarray) -> np.ndarray:
        parts = _parse_obs(np.asarray(obs, dtype=np.float64))
        target = np.asarray(target)
        goal = np.take_along_axis(
            parts["targets"], target[..., None, None].repeat(2, axis=-1), axis=-2
        )[..., 0, :]
        # Always the same elbow branch: choosing the branch nearest the current elbow angle
        # would switch at q1 = 0, where every episode starts, and a policy imitating the
        # expert cannot see which side of that switch it is on (same return either way).
        q_goal = inverse_kinematics(goal, 1.0)
        torque = self.kp * _wrap(q_goal - parts["q"]) - self.kd * parts["qvel"]
        if self.noise:
            torque = torque + self.noise * self.rng.standard_normal(torque.shape)
        return np.clip(torque, -1.0, 1.0) * signs  # signs are +-1, their own inverse

    def act_task(self, obs: np.ndarray, task: ReacherTask) -> np.ndarray:
        return self.act(obs, task.target, task.action_signs)

    def batch_policy(self, tasks: list[ReacherTask]):
        """``act(obs, step)`` for a batch of envs running ``tasks``, as rollouts take it."""
        targets = np.array([t.target for t in tasks])
        signs = np.stack([t.action_signs for t in tasks])
        return lambda obs, _step: self.act(obs, targets, signs)
