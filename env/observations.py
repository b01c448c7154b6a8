"""Observations as the envs return them: a state array, or (``obs_type="pixels_agent_pos"``)
LeRobot's gym keys ``pixels``, ``agent_pos`` and ``environment_state``. The one place that
unpacks them, for single and batched observations alike."""

from __future__ import annotations

import numpy as np


def split_observation(obs: np.ndarray | dict) -> tuple[np.ndarray, np.ndarray | None]:
    """(full state, camera pixels or None): image observations carry the env's full state
    beside the pixels, which is what datasets store as ``observation.state``."""
    if isinstance(obs, dict):
        return obs["environment_state"], obs["pixels"]
    return obs, None
