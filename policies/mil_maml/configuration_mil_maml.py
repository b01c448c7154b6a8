"""Gradient-based meta-imitation (MIL, Finn et al. 2017; ../shared/seeds MIL notes): the
demonstration conditions the policy through inner gradient steps of its behaviour-cloning
loss, not through an embedding. Meta-trained so the adapted weights imitate *another* demo of
the task (the MAML outer loss), like the contextual MIL's objective.

Args beyond the shared ones (configuration_contextual.py):
    inner_steps: gradient steps on the demo (paper: 1).
    inner_lr: their step size.
    inner_grad_clip: each inner gradient is clipped elementwise to +-this (paper: clipped).
    loss_scale: the behaviour-cloning loss's multiplier, inner and outer (the MIL paper scales
        its squared error by 50-100; with clipped inner gradients it is not only a step size).
    bias_transform_dim: a learned vector concatenated to the actor's input (the paper's bias
        transformation: lets the inner step move the first layer's bias freely).
    two_head: the inner loss goes through its own final layer (the paper's "two-head"
        architecture: a learned inner loss), the adapted policy acts through the other.
"""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.configs import PreTrainedConfig

from policies.contextual.configuration_contextual import (
    ContextualPolicyConfig,
    DemoEmbedding,
    Head,
    TrialEmbedding,
)


@PreTrainedConfig.register_subclass("wtl_mil_maml")
@dataclass
class MAMLMILConfig(ContextualPolicyConfig):
    demo_embedding: DemoEmbedding = "gradient"
    trial_embedding: TrialEmbedding = "none"
    head: Head = "mse"
    inner_steps: int = 1
    inner_lr: float = 0.01
    inner_grad_clip: float = 10.0
    loss_scale: float = 1.0
    bias_transform_dim: int = 10
    two_head: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.demo_embedding != "gradient" or self.trial_embedding != "none":
            raise ValueError(
                "MAMLMILConfig: the demo conditions by gradient steps (demo_embedding "
                f"'gradient', trial_embedding 'none'), got {self.demo_embedding!r}, "
                f"{self.trial_embedding!r}"
            )
        if self.image_key:
            raise ValueError("MAMLMILConfig: state-space only for now (image_key must be empty)")
        if self.inner_steps < 1:
            raise ValueError(f"MAMLMILConfig.inner_steps must be >= 1, got {self.inner_steps}")
