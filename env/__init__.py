"""MuJoCo environments of Watch-Try-Learn, registered with gymnasium under ``wtl/``."""

import os

# Offscreen rendering without a display (EGL; Mesa renders on the CPU). Set MUJOCO_GL=glfw
# before importing to use a window instead.
os.environ.setdefault("MUJOCO_GL", "egl")

from gymnasium.envs.registration import register, registry  # noqa: E402

from env.gripper.env import MAX_EPISODE_STEPS as _GRIPPER_STEPS  # noqa: E402
from env.reacher import MAX_EPISODE_STEPS as _REACHER_STEPS  # noqa: E402

if "wtl/Reacher-v0" not in registry:
    register(
        id="wtl/Reacher-v0",
        entry_point="env.reacher:ReacherEnv",
        max_episode_steps=_REACHER_STEPS,
    )

if "wtl/Gripper-v0" not in registry:
    register(
        id="wtl/Gripper-v0",
        entry_point="env.gripper.env:GripperEnv",
        max_episode_steps=_GRIPPER_STEPS,
    )
