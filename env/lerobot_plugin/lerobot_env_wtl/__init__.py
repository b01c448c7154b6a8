"""LeRobot env plugin of Watch-Try-Learn: ``--env.type=wtl_reacher`` and ``--env.type=wtl_gripper``.

LeRobot imports every installed distribution named ``lerobot_env_*`` when its scripts start
(``lerobot.utils.import_utils.register_third_party_plugins``). Importing this registers the two
env configs, and gymnasium ids ``lerobot_env_wtl/Reacher-v0`` and ``lerobot_env_wtl/Gripper-v0``:
our envs (``wtl/...``) with the state observation under LeRobot's gym key ``agent_pos``, which
LeRobot maps to ``observation.state`` (what our state policies read). LeRobot's own
``EnvConfig.create_envs`` builds the vector envs from those ids.

An env made with no task draws one from each reset's seed, so every ``lerobot-eval`` episode
is a new seeded task (the pipeline's meta-test fixes its tasks instead).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import register, registry
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_STATE

from env import GRIPPER_ID, REACHER_ID
from env.gripper.env import GripperEnv
from env.gripper.observation import ACTION_NAMES, STATE_DIM
from env.reacher import ACT_DIM, OBS_DIM, ReacherEnv

PACKAGE = "lerobot_env_wtl"
STATE_KEY = "agent_pos"  # LeRobot's gym key for observation.state


def make_lerobot_env(wtl_id: str, **kwargs) -> gym.Env:
    """One of our envs with its state observation as ``{"agent_pos": float32 state}``."""
    env = gym.make(wtl_id, **kwargs)
    box = env.observation_space
    state = spaces.Box(-np.inf, np.inf, shape=box.shape, dtype=np.float32)
    return gym.wrappers.TransformObservation(
        env, lambda obs: {STATE_KEY: obs.astype(np.float32)}, spaces.Dict({STATE_KEY: state})
    )


for _name, _wtl_id in (("Reacher-v0", REACHER_ID), ("Gripper-v0", GRIPPER_ID)):
    if f"{PACKAGE}/{_name}" not in registry:
        # no max_episode_steps: the wrapped env's own TimeLimit applies
        register(id=f"{PACKAGE}/{_name}", entry_point=make_lerobot_env, kwargs={"wtl_id": _wtl_id})


def _features(state_dim: int, action_dim: int) -> dict[str, PolicyFeature]:
    return {
        ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(action_dim,)),
        STATE_KEY: PolicyFeature(type=FeatureType.STATE, shape=(state_dim,)),
    }


@dataclass
class WTLEnvConfig(EnvConfig):
    """What both env types share: the gym id under this package, the key map, rgb renders."""

    render_mode: str = "rgb_array"  # lerobot-eval records videos of the first episodes
    features_map: dict[str, str] = field(
        default_factory=lambda: {ACTION: ACTION, STATE_KEY: OBS_STATE}
    )

    @property
    def package_name(self) -> str:
        return PACKAGE

    @property
    def gym_kwargs(self) -> dict:
        return {"render_mode": self.render_mode}


@EnvConfig.register_subclass("wtl_reacher")
@dataclass
class WTLReacherEnv(WTLEnvConfig):
    task: str | None = "Reacher-v0"
    fps: int = ReacherEnv.metadata["render_fps"]
    features: dict[str, PolicyFeature] = field(default_factory=lambda: _features(OBS_DIM, ACT_DIM))


@EnvConfig.register_subclass("wtl_gripper")
@dataclass
class WTLGripperEnv(WTLEnvConfig):
    task: str | None = "Gripper-v0"
    fps: int = GripperEnv.metadata["render_fps"]
    features: dict[str, PolicyFeature] = field(
        default_factory=lambda: _features(STATE_DIM, len(ACTION_NAMES))
    )
