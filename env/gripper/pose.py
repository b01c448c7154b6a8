"""A MuJoCo configuration from a stored 25-D gripper state: the inverse of
``GripperEnv.state()``, so viewers can draw a recorded episode in 3-D from its dataset alone
(state-space runs have no camera frames), with the scene's own MJCF geometry.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from env.gripper.env import FINGER_RANGE
from env.gripper.observation import BUTTON_POS, FINGERS, HAND, HAND_ROT, OBJECT_POS, OBJECT_ROT
from env.gripper.scene import BUTTON_BODIES, SceneIds, build_model
from env.gripper.tasks import GripperTask


def quat_of_axis_angle(rotvec: np.ndarray) -> np.ndarray:
    """Axis-angle (the state's orientations) -> MuJoCo's (w, x, y, z) quaternion."""
    quat, angle = np.zeros(4), float(np.linalg.norm(rotvec))
    axis = rotvec / angle if angle > 1e-12 else np.array([0.0, 0.0, 1.0])
    mujoco.mju_axisAngle2Quat(quat, axis, angle)
    return quat


def state_setter(model: mujoco.MjModel) -> Callable[[mujoco.MjData, np.ndarray], None]:
    """``set(data, state)``: poses every body of ``model`` as the state says, kinematics only."""
    ids = SceneIds(model)
    button_joints = [
        model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]
        for name in BUTTON_BODIES
    ]
    # a button body sits on its mocap base; the state holds the body's position, base + press
    base_z = [
        model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{b}_base")][2]
        for b in BUTTON_BODIES
    ]

    def set_state(data: mujoco.MjData, state: np.ndarray) -> None:
        g = ids.gripper_qpos
        data.qpos[g : g + 3] = state[HAND]
        data.qpos[g + 3 : g + 7] = quat_of_axis_angle(state[HAND_ROT])
        for adr in ids.finger_qpos:
            data.qpos[adr] = state[FINGERS] * FINGER_RANGE
        for adr, pos, rot in zip(ids.object_qpos, OBJECT_POS, OBJECT_ROT, strict=True):
            data.qpos[adr : adr + 3] = state[pos]
            data.qpos[adr + 3 : adr + 7] = quat_of_axis_angle(state[rot])
        buttons = np.stack([state[p] for p in BUTTON_POS])
        for mocap, adr, z, button in zip(
            ids.button_mocaps, button_joints, base_z, buttons, strict=True
        ):
            data.mocap_pos[mocap] = (button[0], button[1], z)
            data.qpos[adr] = button[2] - z
        data.mocap_pos[ids.panel_mocap, :2] = buttons[:, :2].mean(axis=0)  # buttons flank it
        mujoco.mj_kinematics(model, data)

    return set_state


def scene_of_task(
    facts: dict,
) -> tuple[mujoco.MjModel, Callable[[mujoco.MjData, np.ndarray], None]]:
    """The model of a task's scene (its object set) and the setter of its states."""
    model = build_model(GripperTask.from_any(facts).object_set)
    return model, state_setter(model)
