"""The gripper's 25-D state, named: the one place its layout is written down (the env fills
it, the expert parses it, datasets name its dims, viewers draw it).

| part                              | slice  |
| --------------------------------- | ------ |
| gripper position (x, y, z)        | 0-2    |
| gripper orientation (axis-angle)  | 3-5    |
| finger opening (0 closed, 1 open) | 6      |
| object 0 position, axis-angle     | 7-12   |
| object 1 position, axis-angle     | 13-18  |
| red button position               | 19-21  |
| blue button position              | 22-24  |
"""

from __future__ import annotations

import numpy as np

from env.gripper.scene import BUTTON_COLOURS

STATE_DIM = 25
IMAGE_SIZE = (220, 300)  # height, width of the scene camera
AGENT_POS_DIM = 7  # the gripper's own dims: what vision policies see besides the camera
HAND, HAND_ROT, FINGERS = slice(0, 3), slice(3, 6), 6
OBJECT_POS = (slice(7, 10), slice(13, 16))
OBJECT_ROT = (slice(10, 13), slice(16, 19))
BUTTONS = slice(19, 25)  # (red xyz, blue xyz)
BUTTON_POS = (slice(19, 22), slice(22, 25))

STATE_NAMES = (
    ["gripper_x", "gripper_y", "gripper_z", "gripper_rx", "gripper_ry", "gripper_rz", "fingers"]
    + [f"object{i}_{c}" for i in range(2) for c in ("x", "y", "z", "rx", "ry", "rz")]
    + [f"{colour}_button_{c}" for colour in BUTTON_COLOURS for c in ("x", "y", "z")]
)
ACTION_NAMES = ["x", "y", "z", "rx", "ry", "rz", "fingers"]


def parse_state(obs: np.ndarray) -> dict[str, np.ndarray]:
    """One state, by part (what the scripted expert plans with)."""
    return {
        "hand": obs[HAND],
        "hand_rot": obs[HAND_ROT],
        "fingers": obs[FINGERS],
        "objects": np.stack([obs[s] for s in OBJECT_POS]),
        "object_rots": np.stack([obs[s] for s in OBJECT_ROT]),
        "buttons": obs[BUTTONS].reshape(2, 3),
    }
