"""WTL Phase I policy pi_I: conditions on the demonstration and samples its actions, so its
trials explore by posterior sampling (paper eq. 1-2; Gaussian head on the reacher)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from policies.contextual.configuration_contextual import (
    ContextualPolicyConfig,
    DemoEmbedding,
    Head,
    TrialEmbedding,
)


@PreTrainedConfig.register_subclass("wtl_trial")
@dataclass
class WTLTrialConfig(ContextualPolicyConfig):
    demo_embedding: DemoEmbedding = "last_state"
    trial_embedding: TrialEmbedding = "none"
    head: Head = "gaussian"
    sample_actions: bool = True
