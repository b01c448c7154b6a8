"""WTL Phase II policy pi_II: conditions on the demonstration, the trial and its rewards,
imitates another demonstration of the same task (paper eq. 3-4)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from policies.contextual.configuration_contextual import (
    ContextualPolicyConfig,
    DemoEmbedding,
    Head,
    TrialEmbedding,
)


@PreTrainedConfig.register_subclass("wtl_retrial")
@dataclass
class WTLRetrialConfig(ContextualPolicyConfig):
    demo_embedding: DemoEmbedding = "last_state"
    trial_embedding: TrialEmbedding = "mean"
    head: Head = "mse"
