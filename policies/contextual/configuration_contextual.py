"""The configuration every wtl policy shares: an actor MLP on [state, context] and a head.

BC, MIL, the WTL trial policy (pi_I) and the WTL re-trial policy (pi_II) are this one
architecture with different defaults (their own ``configuration_*.py``), so the paper's full
gripper architecture is configuration too:

Args most users change:
    hidden_dims: actor MLP widths (paper: 2 x 100).
    head: ``mse`` (deterministic), ``gaussian`` (one learned diagonal Gaussian) or ``mdn``.
    mdn_components: K for the MDN head (paper sweeps 10 and 20).
    demo_embedding: ``none``, ``last_state`` (reacher), ``temporal_conv`` (gripper) or
        ``gradient`` (MAML: the demo conditions by an inner gradient step, wtl_mil_maml).
    trial_embedding: ``none``, ``mean`` (reacher) or ``temporal_conv`` (gripper).
    trial_conv_demo: what the temporal-conv trial embedding sees of the demo at each step:
        ``embedding`` (the original code's: [trial step, reward, success, demo embedding],
        the last two tiled over time) or ``steps`` ([demo step, trial step, reward]).
    sample_actions: sample from the head when acting (the trial policy explores this way).
    optimizer_lr: Adam learning rate (paper: 1e-3 state-space).
Vision (the paper's gripper vision policies):
    image_key: the camera feature (``observation.images.scene``); empty for state policies.
    state_dims: the dims of ``observation.state`` the policy sees (vision: the 7 gripper
        dims, so objects are seen only in the image); empty for all of them.
    keypoints: spatial-softmax keypoints per vision network (2 numbers each).
Other args:
    layer_norm: LayerNorm after each actor hidden layer (paper's gripper actor).
    embedding_hidden / embedding_dim: the mean-embedding MLP and its output width.
    conv_channels / conv_kernel / conv_fc: the temporal-conv embedding.
    subsample_length: U of Algorithm 3, steps per context episode.
    use_trial_success: feed the trial's success (+1/-1) to the actor (gripper pi_II).
    relative_action_dims: action dims the head predicts as offsets from the state dim of the
        same index (gripper: the commanded position relative to the hand, so a small error
        in the network is a small error in the world); normalised by the offsets' own
        stats (``RELATIVE_ACTION_STATS`` in the dataset stats the policy is built with).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, get_args

from lerobot.configs import FeatureType, NormalizationMode, PreTrainedConfig
from lerobot.configs.types import PolicyFeature
from lerobot.optim import AdamConfig

DemoEmbedding = Literal["none", "last_state", "temporal_conv", "gradient"]
TrialEmbedding = Literal["none", "mean", "temporal_conv"]
TrialConvDemo = Literal["embedding", "steps"]
Head = Literal["mse", "gaussian", "mdn"]
STATE_KEY = "observation.state"
ACTION_KEY = "action"
RELATIVE_ACTION_STATS = "action.relative_to_state"
IMAGE_SHAPE = (3, 100, 100)  # the policy's view of a camera frame (env.gripper.camera)


@dataclass
class ContextualPolicyConfig(PreTrainedConfig):
    hidden_dims: list[int] = field(default_factory=lambda: [100, 100])
    layer_norm: bool = False
    head: Head = "mse"
    mdn_components: int = 10
    demo_embedding: DemoEmbedding = "none"
    trial_embedding: TrialEmbedding = "none"
    trial_conv_demo: TrialConvDemo = "embedding"
    embedding_hidden: list[int] = field(default_factory=lambda: [100, 100])
    embedding_dim: int = 32
    conv_channels: list[int] = field(default_factory=lambda: [64, 32])
    conv_kernel: int = 10
    conv_fc: int = 100
    subsample_length: int = 40
    sample_actions: bool = False
    use_trial_success: bool = False
    relative_action_dims: list[int] = field(default_factory=list)
    image_key: str = ""
    state_dims: list[int] = field(default_factory=list)
    keypoints: int = 32
    optimizer_lr: float = 1e-3
    action_low: float | list[float] = -1.0  # the env's action box (per dim or one bound)
    action_high: float | list[float] = 1.0
    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "STATE": NormalizationMode.MEAN_STD,
            "ACTION": NormalizationMode.MEAN_STD,
        }
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        for name, kind in [
            ("head", Head),
            ("demo_embedding", DemoEmbedding),
            ("trial_embedding", TrialEmbedding),
            ("trial_conv_demo", TrialConvDemo),
        ]:
            if getattr(self, name) not in get_args(kind):
                raise ValueError(
                    f"{type(self).__name__}.{name}: {getattr(self, name)!r} not in {get_args(kind)}"
                )
        if self.trial_embedding == "temporal_conv" and self.trial_conv_demo == "steps":
            if self.demo_embedding == "none":
                raise ValueError(
                    f"{type(self).__name__}.trial_conv_demo: 'steps' pairs trial and demo steps; "
                    "set demo_embedding"
                )
        if self.mdn_components < 1 or any(d < 1 for d in self.hidden_dims):
            raise ValueError(
                f"{type(self).__name__}: mdn_components and hidden_dims must be >= 1, got "
                f"{self.mdn_components}, {self.hidden_dims}"
            )

    @property
    def state_dim(self) -> int:
        return self.input_features[STATE_KEY].shape[0]

    @property
    def action_dim(self) -> int:
        return self.output_features[ACTION_KEY].shape[0]

    @property
    def uses_images(self) -> bool:
        return bool(self.image_key)

    @property
    def uses_demo(self) -> bool:
        return self.demo_embedding != "none"

    @property
    def uses_trial(self) -> bool:
        return self.trial_embedding != "none"

    def validate_features(self) -> None:
        if STATE_KEY not in (self.input_features or {}):
            raise ValueError(f"{type(self).__name__}: input feature {STATE_KEY!r} is required")
        if ACTION_KEY not in (self.output_features or {}):
            raise ValueError(f"{type(self).__name__}: output feature {ACTION_KEY!r} is required")
        if self.uses_images and self.image_key not in self.input_features:
            raise ValueError(
                f"{type(self).__name__}: image_key {self.image_key!r} is not an input feature"
            )
        bad = [d for d in self.state_dims if not 0 <= d < self.state_dim]
        if bad:
            raise ValueError(
                f"{type(self).__name__}.state_dims: {bad} not dims of the {self.state_dim}-D state"
            )
        shared = min(self.state_dim, self.action_dim)
        bad = [d for d in self.relative_action_dims if not 0 <= d < shared]
        if bad:
            raise ValueError(
                f"{type(self).__name__}.relative_action_dims: {bad} not dims of both the "
                f"state ({self.state_dim}) and the action ({self.action_dim})"
            )

    @property
    def observation_delta_indices(self) -> None:
        return None

    @property
    def action_delta_indices(self) -> None:
        return None

    @property
    def reward_delta_indices(self) -> None:
        return None

    def get_optimizer_preset(self) -> AdamConfig:
        return AdamConfig(lr=self.optimizer_lr, grad_clip_norm=10.0)

    def get_scheduler_preset(self) -> None:
        return None


def state_action_features(state_dim: int, action_dim: int, image_key: str = "") -> dict[str, dict]:
    """``input_features`` / ``output_features`` kwargs for a policy config (with the camera
    view, 3 x 100 x 100, for vision policies)."""
    inputs = {STATE_KEY: PolicyFeature(FeatureType.STATE, (state_dim,))}
    if image_key:
        inputs[image_key] = PolicyFeature(FeatureType.VISUAL, IMAGE_SHAPE)
    return {
        "input_features": inputs,
        "output_features": {ACTION_KEY: PolicyFeature(FeatureType.ACTION, (action_dim,))},
    }
