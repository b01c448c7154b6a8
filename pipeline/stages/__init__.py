"""Stage functions. Importing this package registers them (see pipeline.registry)."""

from pipeline.stages import collect_trials, evaluate, reacher_demos, train_policy  # noqa: F401
