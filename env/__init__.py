"""MuJoCo environments of Watch-Try-Learn, registered with gymnasium under ``wtl/``."""

from gymnasium.envs.registration import register, registry

from env.reacher import MAX_EPISODE_STEPS as _REACHER_STEPS

if "wtl/Reacher-v0" not in registry:
    register(
        id="wtl/Reacher-v0",
        entry_point="env.reacher:ReacherEnv",
        max_episode_steps=_REACHER_STEPS,
    )
