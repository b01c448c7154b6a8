"""WTL Phase I policy pi_I: conditions on the demonstration and samples its actions, so its
trials explore by posterior sampling (paper eq. 1-2; Gaussian head on the reacher)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from policies.contextual.configuration_contextual import ContextualPolicyConfig


@PreTrainedConfig.register_subclass("wtl_trial")
@dataclass
class WTLTrialConfig(ContextualPolicyConfig):
    demo_embedding: str = "last_state"
    trial_embedding: str = "none"
    head: str = "gaussian"
    sample_actions: bool = True
