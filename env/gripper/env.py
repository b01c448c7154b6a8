"""The gripper environment of Watch-Try-Learn (paper appendix A), in MuJoCo with gymnasium.

A free-floating two-finger gripper above a table with two kitchenware objects (one per half)
and a panel with a red and a blue button. The gripper follows a mocap target through a weld
(Meta-World style); the action is the commanded pose, approached at most ``max_speed``.

Observation ("state", 25): gripper position, axis-angle orientation and finger opening (7),
both objects' positions and axis-angles (12), the red and blue buttons' positions (6); the
named layout is ``env.gripper.observation``.

``obs_type="pixels_agent_pos"`` gives ``{"pixels": 220x300x3 uint8 from the scene camera,
"agent_pos": the first 7 values, "environment_state": all 25}`` instead (LeRobot's gym env
keys). Vision policies read pixels and agent_pos; the full state is there for the scripted
expert and for storing alongside the images.

Action (7): commanded gripper position (3), axis-angle orientation relative to fingers-down
(3), finger opening in [0, 1] (1). 20 physics steps of 5 ms per action: 10 Hz, 50 steps = 5 s.

Reward 1 and termination on success (``info["is_success"]``), else 0. ``info`` also carries
``episode_facts`` (see ``env.gripper.outcomes``) for the failure analysis.

Reset with ``options={"task": GripperTask(...)}`` (or set ``env.task``); the task's
``arrangement`` picks its original (demonstration) layout or a swapped one drawn from the
reset seed. ``options={"layout": Layout}`` forces an exact layout.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

from env import GRIPPER_STEPS
from env.gripper import outcomes
from env.gripper.layout import Layout, gripper_start, original_layout, swapped_layout
from env.gripper.objects import object_set
from env.gripper.observation import (
    AGENT_POS_DIM,
    BUTTONS,
    FINGERS,
    HAND,
    HAND_ROT,
    IMAGE_SIZE,
    OBJECT_POS,
    OBJECT_ROT,
    STATE_DIM,
)
from env.gripper.scene import EDGES, SCENE_XML, TABLE_INNER, SceneIds, build_model
from env.gripper.tasks import GripperTask
from env.task_slot import TaskSlot

MAX_EPISODE_STEPS = GRIPPER_STEPS
FRAME_SKIP = 20
CONTACT_EVERY = 4  # physics steps between contact reads (20 ms)
ACT_DIM = 7
FINGER_RANGE = 0.06  # finger joint travel (m)
# commanded position limits: inside the rims, from just above the table to 0.3 m
WORKSPACE = np.array([[-TABLE_INNER[0], -TABLE_INNER[1], 0.01], [*TABLE_INNER, 0.3]])
OBS_TYPES = ("state", "pixels_agent_pos")


def axis_angle(quat: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    mujoco.mju_quat2Vel(out, quat, 1.0)
    return out


def pair(low: int, high: int) -> int:
    """The code of a contact between geom owners ``low`` < ``high`` (see SceneIds)."""
    return low * 16 + high


def yaw_quat(yaw: float) -> np.ndarray:
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


class GripperEnv(TaskSlot, MujocoEnv):
    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 10}

    def __init__(
        self,
        task: GripperTask | dict | None = None,
        obs_type: str = "state",
        max_speed: float = 0.5,  # m/s of the commanded pose
        max_turn: float = 6.0,  # rad/s
        render_mode: str | None = None,
        width: int = IMAGE_SIZE[1],
        height: int = IMAGE_SIZE[0],
    ):
        if obs_type not in OBS_TYPES:
            raise ValueError(f"GripperEnv obs_type {obs_type!r}: expected one of {OBS_TYPES}")
        self.obs_type = obs_type
        self.task = GripperTask.from_any(task) if task is not None else None
        self._object_set = self.task.object_set if self.task is not None else 0
        self.max_step = max_speed * FRAME_SKIP * 0.005
        self.max_turn = max_turn * FRAME_SKIP * 0.005
        MujocoEnv.__init__(
            self,
            str(SCENE_XML),
            FRAME_SKIP,
            observation_space=self._observation_space(obs_type, height, width),
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name="scene",
        )
        low = np.concatenate([WORKSPACE[0], [-np.pi] * 3, [0.0]]).astype(np.float32)
        high = np.concatenate([WORKSPACE[1], [np.pi] * 3, [1.0]]).astype(np.float32)
        self.action_space = spaces.Box(low, high, dtype=np.float32)
        self._bind()
        self.layout: Layout | None = None
        self.facts = outcomes.new_facts()

    @staticmethod
    def _observation_space(obs_type: str, height: int, width: int) -> spaces.Space:
        state = spaces.Box(-np.inf, np.inf, shape=(STATE_DIM,), dtype=np.float64)
        if obs_type == "state":
            return state
        return spaces.Dict(
            {
                "pixels": spaces.Box(0, 255, shape=(height, width, 3), dtype=np.uint8),
                "agent_pos": spaces.Box(-np.inf, np.inf, shape=(AGENT_POS_DIM,), dtype=np.float64),
                "environment_state": state,
            }
        )

    # -- model per object set --------------------------------------------------------------
    def _initialize_simulation(self):
        model = build_model(self._object_set)
        return model, mujoco.MjData(model)

    def _bind(self) -> None:
        self.ids = SceneIds(self.model)
        self._objects = object_set(self._object_set).objects
        self._grasp_offset = np.array([[0.0, 0.0, o.grasp_height] for o in self._objects])

    def _use_object_set(self, index: int) -> None:
        if index == self._object_set:
            return
        self._object_set = index
        self.model, self.data = self._initialize_simulation()
        self._bind()
        renderer = self.mujoco_renderer
        renderer.close()
        self.mujoco_renderer = MujocoRenderer(
            self.model, self.data, None, self.width, self.height, 1000, None, "scene", None
        )

    # -- gymnasium API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        options = options or {}
        if "task" in options:
            self.task = GripperTask.from_any(options["task"])
        if not self.task_given:
            # seed np_random here (gymnasium's Env.reset) and draw from it: the task is the
            # seed's, and a later unseeded reset draws on from the same stream
            gym.Env.reset(self, seed=seed)
            self.play_drawn(GripperTask.draw(self.np_random))
            seed = None  # seeded already: MujocoEnv.reset must not reseed
        self._use_object_set(self.task.object_set)
        self._forced_layout = options.get("layout")
        return super().reset(seed=seed, options=options)

    def reset_model(self):
        task, rng, ids = self.task, self.np_random, self.ids
        layout = self._forced_layout
        if layout is None:
            layout = original_layout(task.layout_seed)
            if task.arrangement == "swapped":
                layout = swapped_layout(layout, rng)
        self.layout = layout
        self.target = task.target()
        qpos, qvel = self.init_qpos.copy(), np.zeros(self.model.nv)
        start = gripper_start(rng)
        g = ids.gripper_qpos
        qpos[g : g + 3], qpos[g + 3 : g + 7] = start, (1.0, 0.0, 0.0, 0.0)
        for i, adr in enumerate(ids.object_qpos):
            qpos[adr : adr + 2], qpos[adr + 2] = layout.object_xy[i], 0.0005
            qpos[adr + 3 : adr + 7] = yaw_quat(layout.object_yaw[i])
        for adr in ids.finger_qpos:
            qpos[adr] = FINGER_RANGE
        self.data.mocap_pos[ids.target_mocap] = start
        self.data.mocap_quat[ids.target_mocap] = (1.0, 0.0, 0.0, 0.0)
        self.data.mocap_pos[ids.panel_mocap, :2] = layout.panel_xy
        for i, mocap in enumerate(ids.button_mocaps):
            self.data.mocap_pos[mocap, :2] = layout.button_xy[i]
        self.data.ctrl[0] = FINGER_RANGE
        self.set_state(qpos, qvel)
        self._start_xy = self.data.xpos[ids.object_bodies, :2].copy()
        self.facts = outcomes.new_facts()
        self._update_facts(set())
        return self._get_obs()

    def _get_reset_info(self) -> dict[str, Any]:
        return {
            "task": self.task.to_dict(),
            "arrangement": self.task.arrangement,
            "layout": self.layout.to_dict(),
            "target_slot": self.target.slot,
            "is_success": False,
            "episode_facts": self.facts.copy(),
        }

    def step(self, action):
        action = np.asarray(action, dtype=np.float64)
        data, ids = self.data, self.ids
        mocap = ids.target_mocap
        goal = np.clip(action[:3], WORKSPACE[0], WORKSPACE[1])
        delta = goal - data.mocap_pos[mocap]
        norm = np.sqrt(delta @ delta)
        if norm > self.max_step:
            delta *= self.max_step / norm
        data.mocap_pos[mocap] += delta
        self._turn_mocap(action[3:6])
        data.ctrl[0] = np.clip(action[6], 0.0, 1.0) * FINGER_RANGE
        # Contacts are read every few physics steps, not only at the end of the action: a
        # pushed object can hit the other and bounce off within one 0.1 s action.
        touching: set[int] = set()
        for _ in range(self.frame_skip // CONTACT_EVERY):
            mujoco.mj_step(self.model, data, nstep=CONTACT_EVERY)
            if data.ncon:
                touching.update(self._touching())
        self._update_facts(touching)
        success = outcomes.is_success(self.task.family, self.target, self.facts)
        info = {"is_success": success, "episode_facts": self.facts.copy()}
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), float(success), success, False, info

    # -- internals -------------------------------------------------------------------------
    def _turn_mocap(self, rotvec: np.ndarray) -> None:
        """Rotate the mocap target toward ``rotvec`` (axis-angle), at most ``max_turn``."""
        goal, current = np.zeros(4), self.data.mocap_quat[self.ids.target_mocap]
        angle = np.sqrt(rotvec @ rotvec)
        axis = rotvec / angle if angle > 1e-9 else np.array([0.0, 0.0, 1.0])
        mujoco.mju_axisAngle2Quat(goal, axis, angle)
        turn = np.zeros(3)
        mujoco.mju_subQuat(turn, goal, current)  # goal = current * exp(turn)
        size = np.sqrt(turn @ turn)
        if size > self.max_turn:
            turn *= self.max_turn / size
        mujoco.mju_quatIntegrate(current, turn, 1.0)

    def _touching(self) -> list[int]:
        """Pair codes (``low * 16 + high`` of geom owner codes) of the current contacts."""
        geoms = self.data.contact.geom[: self.data.ncon]
        return self.ids.pair_code[geoms[:, 0], geoms[:, 1]].tolist()

    def _update_facts(self, touching: set[int]) -> None:
        data, ids, facts = self.data, self.ids, self.facts
        tcp = data.xpos[ids.gripper_body]
        objects = data.xpos[ids.object_bodies]
        grasp_points = objects + self._grasp_offset
        buttons = data.xpos[ids.button_bodies]
        reach_object = np.sqrt(((grasp_points - tcp) ** 2).sum(axis=1))
        reach_button = np.sqrt(((buttons - tcp) ** 2).sum(axis=1))
        np.minimum(facts[outcomes.REACH_OBJECT], reach_object, out=facts[outcomes.REACH_OBJECT])
        np.minimum(facts[outcomes.REACH_BUTTON], reach_button, out=facts[outcomes.REACH_BUTTON])
        np.maximum(facts[outcomes.LIFTED], objects[:, 2], out=facts[outcomes.LIFTED])
        if not touching:
            return
        for i in range(2):
            if pair(ids.GRIPPER, ids.BUTTON0 + i) in touching:
                facts[outcomes.PRESSED.start + i] = 1.0
        if pair(ids.OBJECT0, ids.OBJECT1) in touching:
            moved = np.sqrt(((objects[:, :2] - self._start_xy) ** 2).sum(axis=1))
            if moved[0] != moved[1]:
                facts[outcomes.SLID.start + int(moved[1] > moved[0])] = 1.0
        for i in range(2):
            if facts[outcomes.LIFTED.start + i] <= outcomes.PLACE_LIFT_HEIGHT:
                continue
            for e in range(len(EDGES)):
                if pair(ids.OBJECT0 + i, ids.EDGE0 + e) in touching:
                    facts[outcomes.PLACED.start + i * len(EDGES) + e] = 1.0

    def state(self) -> np.ndarray:
        data, ids = self.data, self.ids
        obs = np.empty(STATE_DIM)
        g = ids.gripper_body
        obs[HAND] = data.xpos[g]
        obs[HAND_ROT] = axis_angle(data.xquat[g])
        obs[FINGERS] = data.qpos[ids.finger_qpos[0]] / FINGER_RANGE
        for i, body in enumerate(ids.object_bodies):
            obs[OBJECT_POS[i]] = data.xpos[body]
            obs[OBJECT_ROT[i]] = axis_angle(data.xquat[body])
        obs[BUTTONS] = data.xpos[ids.button_bodies].ravel()
        return obs

    def _get_obs(self):
        state = self.state()
        if self.obs_type == "state":
            return state
        return {
            "pixels": self.mujoco_renderer.render("rgb_array"),
            "agent_pos": state[:AGENT_POS_DIM],
            "environment_state": state,
        }
