"""Behaviour cloning: the actor alone, conditioned on nothing (the paper's BC baseline)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from policies.contextual.configuration_contextual import (
    ContextualPolicyConfig,
    DemoEmbedding,
    Head,
    TrialEmbedding,
)


@PreTrainedConfig.register_subclass("wtl_bc")
@dataclass
class BCConfig(ContextualPolicyConfig):
    demo_embedding: DemoEmbedding = "none"
    trial_embedding: TrialEmbedding = "none"
    head: Head = "mse"
