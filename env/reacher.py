"""The reacher toy of Watch-Try-Learn (paper appendix B), in MuJoCo with the gymnasium API.

A 2-DOF planar arm and two targets at random positions (new ones every episode). A task is
which target to reach plus, per joint, whether the joint's action is reversed (each with
probability 0.5). The observation shows both targets in a fixed slot order and never says
which one is right, nor which joints are reversed: a demonstration tells the target, only
the agent's own trial can tell the dynamics.

| Observation (12)  | index |
| ----------------- | ----- |
| cos(q0), cos(q1)  | 0-1   |
| sin(q0), sin(q1)  | 2-3   |
| target 0 (x, y)   | 4-5   |
| target 1 (x, y)   | 6-7   |
| q0', q1'          | 8-9   |
| fingertip (x, y)  | 10-11 |

Action (2): joint torques in [-1, 1], multiplied by -1 on reversed joints.
Reward (eq. 5): -|tip - target| - |a|^2 per step. Episodes last 50 steps (truncation, no
termination). ``info["is_success"]`` is True when the tip is within ``success_radius`` of the
right target.

Select a task with ``env.reset(options={"task": ReacherTask(...)})``; without one the env keeps
its current task (a random one at first).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

from env import REACHER_STEPS
from env.task_slot import TaskSlot

DATA_FILES = ("assets/reacher.xml",)  # hashed into the code version of what imports this
ASSET = Path(__file__).parent / DATA_FILES[0]
MAX_EPISODE_STEPS = REACHER_STEPS
OBS_DIM = 12
ACT_DIM = 2
LINK_LENGTHS = (0.1, 0.11)  # shoulder->elbow, elbow->fingertip (from the MJCF)


@dataclass(frozen=True)
class ReacherTask:
    target: int  # which target slot (0 or 1) is the right one
    reversed: tuple[bool, bool]  # per joint: is the action sign flipped?

    @property
    def action_signs(self) -> np.ndarray:
        return np.where(np.asarray(self.reversed), -1.0, 1.0)

    def describe(self) -> str:
        flips = ",".join("reversed" if r else "normal" for r in self.reversed)
        return f"reach target {self.target} (joints {flips})"

    def to_dict(self) -> dict[str, Any]:
        return {"target": int(self.target), "reversed": [bool(r) for r in self.reversed]}

    @classmethod
    def from_any(cls, task: ReacherTask | dict) -> ReacherTask:
        if isinstance(task, ReacherTask):
            return task
        try:
            target, rev = int(task["target"]), tuple(bool(r) for r in task["reversed"])
        except (KeyError, TypeError) as err:
            raise ValueError(f"reacher task needs 'target' and 'reversed', got {task!r}") from err
        if target not in (0, 1) or len(rev) != 2:
            raise ValueError(f"reacher task: target must be 0/1 and reversed 2 flags: {task!r}")
        return cls(target, rev)

    @classmethod
    def sample(cls, rng: np.random.Generator) -> ReacherTask:
        return cls(int(rng.integers(2)), tuple(bool(b) for b in rng.random(2) < 0.5))


def sample_targets(rng: np.random.Generator, radius: float = 0.2, min_gap: float = 0.1):
    """Two target positions in the arm's reach, at least ``min_gap`` apart."""
    while True:
        points = rng.uniform(-radius, radius, size=(2, 2))
        if np.all(np.linalg.norm(points, axis=1) < radius) and np.all(
            np.linalg.norm(points, axis=1) > 0.05
        ):
            if np.linalg.norm(points[0] - points[1]) > min_gap:
                return points


class ReacherEnv(TaskSlot, MujocoEnv):
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 50}

    def __init__(
        self,
        task: ReacherTask | dict | None = None,
        frame_skip: int = 2,
        control_cost_weight: float = 1.0,
        distance_weight: float = 1.0,
        success_radius: float = 0.02,
        render_mode: str | None = None,
        width: int = 240,
        height: int = 240,
    ):
        self._control_cost_weight = control_cost_weight
        self._distance_weight = distance_weight
        self.success_radius = success_radius
        observation_space = spaces.Box(-np.inf, np.inf, shape=(OBS_DIM,), dtype=np.float64)
        MujocoEnv.__init__(
            self,
            str(ASSET),
            frame_skip,
            observation_space=observation_space,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name="top",
        )
        self.task = ReacherTask.from_any(task) if task is not None else None
        self._signs = (1.0, 1.0)
        self._goal = (0.0, 0.0)
        self._tip = self.data.body("fingertip").xpos  # live views into mjData
        self._targets = self.data.mocap_pos
        self._obs = np.zeros(OBS_DIM)
        self.targets_xy = np.zeros((2, 2))

    # -- gymnasium API -------------------------------------------------------------------
    def step(self, action):
        # Plain float arithmetic: on a 2-link arm numpy's per-call overhead would cost more
        # than the physics (the env must stay within 70% of a raw mj_step loop).
        a0, a1 = float(action[0]), float(action[1])
        ctrl = self.data.ctrl
        ctrl[0] = a0 * self._signs[0]
        ctrl[1] = a1 * self._signs[1]
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        distance = self._distance()
        reward = -self._distance_weight * distance - self._control_cost_weight * (a0 * a0 + a1 * a1)
        info = {"is_success": distance < self.success_radius, "distance": distance}
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), reward, False, False, info

    def reset_model(self):
        # called by MujocoEnv.reset after super().reset(seed) seeded self.np_random
        options = self._reset_options or {}
        if "task" in options:
            self.task = ReacherTask.from_any(options["task"])
        if not self.task_given:
            self.play_drawn(ReacherTask.sample(self.np_random))
        self._signs = tuple(float(x) for x in self.task.action_signs)
        qpos = self.init_qpos + self.np_random.uniform(-0.1, 0.1, size=self.model.nq)
        qvel = self.init_qvel + self.np_random.uniform(-0.005, 0.005, size=self.model.nv)
        self.targets_xy = sample_targets(self.np_random)
        self._targets[:, :2] = self.targets_xy
        self._obs[4:8] = self.targets_xy.ravel()
        self._goal = tuple(float(x) for x in self.targets_xy[self.task.target])
        self.set_state(qpos, qvel)
        return self._get_obs()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._reset_options = options
        return super().reset(seed=seed, options=options)

    def _get_reset_info(self) -> dict[str, Any]:
        return {"task": self.task.to_dict(), "is_success": False}

    # -- internals -----------------------------------------------------------------------
    def _distance(self) -> float:
        tip, (gx, gy) = self._tip, self._goal
        return math.hypot(tip[0] - gx, tip[1] - gy)

    def _get_obs(self) -> np.ndarray:
        obs, q = self._obs, self.data.qpos
        np.cos(q, out=obs[0:2])
        np.sin(q, out=obs[2:4])
        obs[8:10] = self.data.qvel  # obs[4:8], the targets, is set once per episode
        obs[10:12] = self._tip[:2]
        return obs.copy()
