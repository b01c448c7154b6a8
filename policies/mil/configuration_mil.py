"""Meta-imitation (contextual MIL): conditions on one demonstration, imitates another demo
of the same task (paper eq. 1-2); the same architecture as the WTL trial policy, no Phase II."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from policies.contextual.configuration_contextual import (
    ContextualPolicyConfig,
    DemoEmbedding,
    Head,
    TrialEmbedding,
)


@PreTrainedConfig.register_subclass("wtl_mil")
@dataclass
class MILConfig(ContextualPolicyConfig):
    demo_embedding: DemoEmbedding = "last_state"
    trial_embedding: TrialEmbedding = "none"
    head: Head = "mse"
