"""What a keypoint encoder's pose objective regresses: per suite, the positions in a state
that a camera frame shows, as a (N, D) array.

The gripper's: the gripper, the two objects ordered left to right, the two buttons (x, y, z
each). Ordered, not as "object 0" and "object 1": which object is which depends on the
task's object set, and the held-out objects look like no training object, so an image says
where the objects are, not which is the first. Kept apart from the suites (pipeline.suites),
so that adding it changed no demos stage's version: only the encoder's stage imports it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from env import GRIPPER_ID
from env.gripper.observation import BUTTON_POS, HAND, OBJECT_POS


def gripper_positions(states: np.ndarray) -> dict[str, np.ndarray]:
    """(N, 25) gripper states -> part -> (N, 3) positions."""
    first, second = states[:, OBJECT_POS[0]], states[:, OBJECT_POS[1]]
    left = first[:, :1] <= second[:, :1]
    return {
        "gripper": states[:, HAND],
        "left object": np.where(left, first, second),
        "right object": np.where(left, second, first),
        "red button": states[:, BUTTON_POS[0]],
        "blue button": states[:, BUTTON_POS[1]],
    }


POSITIONS: dict[str, Callable[[np.ndarray], dict[str, np.ndarray]]] = {
    GRIPPER_ID: gripper_positions
}


def scene_positions(env_id: str, states: np.ndarray) -> np.ndarray:
    """(N, state dim) states of ``env_id`` -> (N, D) positions, every part's x, y, z."""
    if env_id not in POSITIONS:
        known = sorted(POSITIONS)
        raise ValueError(f"{env_id}: no scene positions for a pose objective (known: {known})")
    parts = POSITIONS[env_id](np.asarray(states))
    return np.concatenate(list(parts.values()), axis=1).astype(np.float32)
