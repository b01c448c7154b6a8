"""LeRobot's processor factory for ``wtl_trial`` (found by name beside the config)."""

from policies.contextual.processor_contextual import make_contextual_pre_post_processors

make_wtl_trial_pre_post_processors = make_contextual_pre_post_processors
