"""A top-down sketch of a scene's state: named point tracks, for viewers of state-only data."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class ScenePoints:
    xy: np.ndarray  # (T, k, 2) in viewer units (mm, y pointing down as on a screen)
    radii: list[float]
    colors: list[tuple[int, int, int]]
    labels: list[str]


def to_view(xy_metres: np.ndarray) -> np.ndarray:
    """Metres with y up (the envs' frame) -> millimetres with y down (a 2-D view's)."""
    view = np.asarray(xy_metres, dtype=np.float64) * 1000.0
    view[..., 1] *= -1
    return view
