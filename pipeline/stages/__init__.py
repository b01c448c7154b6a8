"""Stage functions. Importing this package registers them (see pipeline.registry)."""

from pipeline.stages import reacher_demos  # noqa: F401
