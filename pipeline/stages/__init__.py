"""Stage functions. Importing this package registers them (see pipeline.registry)."""

from pipeline.stages import (  # noqa: F401
    collect_trials,
    evaluate,
    gripper_demos,
    reacher_demos,
    train_policy,
)
