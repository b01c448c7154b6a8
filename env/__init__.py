"""MuJoCo environments of Watch-Try-Learn, registered with gymnasium under ``wtl/``.

Registration names entry points by string, so importing this package imports no env module:
a stage that needs only the reacher never reads (or hashes) the gripper's code.
"""

import os

# Offscreen rendering without a display (EGL; Mesa renders on the CPU). Set MUJOCO_GL=glfw
# before importing to use a window instead.
os.environ.setdefault("MUJOCO_GL", "egl")

from gymnasium.envs.registration import register, registry  # noqa: E402

REACHER_ID, GRIPPER_ID = "wtl/Reacher-v0", "wtl/Gripper-v0"
REACHER_STEPS = 50  # env.reacher.MAX_EPISODE_STEPS
GRIPPER_STEPS = 50  # env.gripper.env.MAX_EPISODE_STEPS

if REACHER_ID not in registry:
    register(id=REACHER_ID, entry_point="env.reacher:ReacherEnv", max_episode_steps=REACHER_STEPS)

if GRIPPER_ID not in registry:
    register(
        id=GRIPPER_ID, entry_point="env.gripper.env:GripperEnv", max_episode_steps=GRIPPER_STEPS
    )
