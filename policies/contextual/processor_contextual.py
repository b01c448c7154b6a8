"""LeRobot pre/post-processors of every ``wtl_*`` policy, saved beside each checkpoint.

Normalisation stays inside the model (``policies.blocks.normalize``): a context policy also
normalises its demo and trial episodes (``demo.observation.state``, ``trial.action``, ...), picks
``state_dims`` and offsets ``relative_action_dims`` before scaling, none of which LeRobot's
``NormalizerProcessorStep`` knows about; keeping it there keeps the numbers identical. So the
processors do what is left: rename, add a batch dim and move to the policy's device on the
way in, back to the CPU on the way out (LeRobot's own default steps, with no normaliser).
"""

from __future__ import annotations

from typing import Any

from lerobot.configs import PreTrainedConfig
from lerobot.processor import PolicyAction, PolicyProcessorPipeline
from lerobot.processor.factory import (
    make_default_policy_processor_steps,
    make_policy_processor_pipelines,
)


def make_contextual_pre_post_processors(
    config: PreTrainedConfig, dataset_stats: dict | None = None
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    """(preprocessor, postprocessor); ``dataset_stats`` is accepted as LeRobot passes it, and
    unused (the model holds its normalisation stats)."""
    steps = make_default_policy_processor_steps(config)
    return make_policy_processor_pipelines(
        input_steps=[steps.rename_observations, steps.add_batch_dim, steps.to_device],
        output_steps=[steps.to_cpu],
    )
