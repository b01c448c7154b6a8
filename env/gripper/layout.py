"""Scene layouts: where the objects, the button panel and the buttons are.

A task's ``original`` layout (the one its demonstration is shown in) is drawn from the task's
``layout_seed``: one object on each half of the table, the panel at the back, the red button
left or right. Its ``swapped`` layouts, drawn from the episode's seed, move each object to a
random place on the other half and swap the two buttons (paper appendix A.1), so
``swapped_layout(original_layout(task), rng)`` is "the swapped layout of this demonstration's
layout".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# table top: x in [-0.38, 0.38] (left, right), y in [-0.28, 0.28] (near, far) inside the rims
OBJECT_X = (0.09, 0.24)  # |x| range of an object's centre on its half
OBJECT_Y = (-0.18, 0.06)
PANEL_X = (-0.12, 0.12)
PANEL_Y = (0.17, 0.22)
BUTTON_OFFSET = 0.05  # buttons sit at panel x -+ this
GRIPPER_START = ((-0.08, 0.08), (-0.12, -0.02), (0.2, 0.26))  # x, y, z ranges


@dataclass(frozen=True)
class Layout:
    object_xy: np.ndarray  # (2, 2) per object slot
    object_yaw: np.ndarray  # (2,)
    panel_xy: np.ndarray  # (2,)
    button_xy: np.ndarray  # (2, 2) per button colour (0 = red)

    @property
    def object_sides(self) -> tuple[int, int]:
        """0 = left half, 1 = right half, per object slot."""
        return tuple(int(x > 0) for x in self.object_xy[:, 0])

    def to_dict(self) -> dict:
        return {k: np.asarray(v).round(5).tolist() for k, v in self.__dict__.items()}


def _object_place(rng: np.random.Generator, side: int) -> tuple[np.ndarray, float]:
    x = rng.uniform(*OBJECT_X) * (1 if side else -1)
    return np.array([x, rng.uniform(*OBJECT_Y)]), float(rng.uniform(-np.pi, np.pi))


def original_layout(layout_seed: int) -> Layout:
    rng = np.random.default_rng(layout_seed)
    first_side = int(rng.integers(2))
    places = [_object_place(rng, side) for side in (first_side, 1 - first_side)]
    panel = np.array([rng.uniform(*PANEL_X), rng.uniform(*PANEL_Y)])
    red_side = -1 if rng.integers(2) == 0 else 1
    offsets = np.array([[red_side * BUTTON_OFFSET, 0.0], [-red_side * BUTTON_OFFSET, 0.0]])
    return Layout(
        object_xy=np.stack([p for p, _ in places]),
        object_yaw=np.array([yaw for _, yaw in places]),
        panel_xy=panel,
        button_xy=panel + offsets,
    )


def swapped_layout(original: Layout, rng: np.random.Generator) -> Layout:
    """Objects to random places on the other half, the two buttons swapped."""
    places = [_object_place(rng, 1 - side) for side in original.object_sides]
    return Layout(
        object_xy=np.stack([p for p, _ in places]),
        object_yaw=np.array([yaw for _, yaw in places]),
        panel_xy=original.panel_xy.copy(),
        button_xy=original.button_xy[::-1].copy(),
    )


def gripper_start(rng: np.random.Generator) -> np.ndarray:
    return np.array([rng.uniform(*bounds) for bounds in GRIPPER_START])
