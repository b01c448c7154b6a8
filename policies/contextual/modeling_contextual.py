"""The shared policy model: context embeddings + actor MLP + action head.

Batches (all tensors, unnormalised; the policy normalises with the stats it was built with):

    observation.state        (B, T, S) or (B, S)   states to act in (target demo at training)
    action                   (B, T, A) or (B, A)   target actions (training only)
    demo.observation.state   (B, Td, S)            the conditioning demonstration
    trial.observation.state  (B, Tt, S)            the trial (pi_II only)
    trial.action             (B, Tt, A)
    trial.reward             (B, Tt)
    trial.success            (B,)                  +1 / -1
    trial.mask               (B, Tt)               valid steps of padded trials (mean embedding)

Vision policies (``image_key`` set, e.g. ``observation.images.scene``) also take the camera
views (uint8 or [0, 1], 3 x 100 x 100) under ``<image_key>``, ``demo.<image_key>`` and
``trial.<image_key>``, shaped like the matching states but for the last three dims.

Context is computed once per episode (``embed_context``) and reused at every step.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from lerobot.policies.pretrained import PreTrainedPolicy
from torch import Tensor

from policies.blocks.embeddings import MeanTransitionEmbedding, TemporalConvEmbedding
from policies.blocks.heads import make_head
from policies.blocks.mlp import mlp, output_width
from policies.blocks.normalize import Normalizer
from policies.blocks.vision import VisionEncoder
from policies.contextual.configuration_contextual import (
    ACTION_KEY,
    RELATIVE_ACTION_STATS,
    STATE_KEY,
    ContextualPolicyConfig,
)
from policies.contextual.processor_contextual import make_contextual_pre_post_processors

DEMO_STATE = "demo.observation.state"
DEMO_ACTION = "demo.action"  # (B, Td, A) the demo's actions (MAML's inner step imitates them)
TRIAL_STATE = "trial.observation.state"
TRIAL_ACTION = "trial.action"
TRIAL_REWARD = "trial.reward"
TRIAL_SUCCESS = "trial.success"
TRIAL_MASK = "trial.mask"  # (B, Tt) valid steps of padded trials


class ContextualPolicy(PreTrainedPolicy):
    """Base of BC, MIL, WTL trial and re-trial policies (each a thin subclass)."""

    config_class = ContextualPolicyConfig
    name = "wtl_contextual"

    def __init__(self, config: ContextualPolicyConfig, dataset_stats: dict | None = None, **_):
        super().__init__(config)
        s, a = self._init_inputs(config, dataset_stats or {})
        self._build_networks(config, s, a)

    def _build_networks(self, config: ContextualPolicyConfig, s: int, a: int) -> None:
        """The embeddings, the actor and the head, for ``s`` state dims seen and ``a`` action
        dims (a subclass conditioning another way builds its own)."""
        u = config.subsample_length
        if config.demo_embedding == "gradient":
            raise ValueError(
                f"{type(self).__name__}: demo_embedding 'gradient' is the MAML policy's "
                "(wtl_mil_maml)"
            )

        # per step of an episode (and of the current observation): [image keypoints, state];
        # the actor's and the embeddings' vision networks have separate weights
        self.frame_encoder = self.episode_encoder = None
        step = s
        if config.uses_images:
            self.frame_encoder = VisionEncoder(keypoints=config.keypoints)
            self.episode_encoder = VisionEncoder(keypoints=config.keypoints)
            step += self.frame_encoder.output_dim

        context_dim = 0
        self.demo_embedding = None
        if config.demo_embedding == "last_state":
            context_dim += step
        elif config.demo_embedding == "temporal_conv":
            self.demo_embedding = TemporalConvEmbedding(
                step,
                u,
                tuple(config.conv_channels),
                config.conv_kernel,
                config.conv_fc,
                config.embedding_dim,
            )
            context_dim += config.embedding_dim
        self.trial_embedding = None
        if config.trial_embedding == "mean":
            self.trial_embedding = MeanTransitionEmbedding(
                s, a, config.embedding_hidden, config.embedding_dim
            )
            context_dim += config.embedding_dim
        elif config.trial_embedding == "temporal_conv":
            self.trial_embedding = TemporalConvEmbedding(
                self._trial_step_width(step, context_dim),
                u,
                tuple(config.conv_channels),
                config.conv_kernel,
                config.conv_fc,
                config.embedding_dim,
            )
            context_dim += config.embedding_dim
        if config.use_trial_success:
            context_dim += 1
        self.context_dim = context_dim
        self.actor = mlp(step + context_dim, config.hidden_dims, layer_norm=config.layer_norm)
        self.feature_width = output_width(config.hidden_dims, step + context_dim)
        self.head = make_head(config.head, self.feature_width, a, config.mdn_components)

    def _trial_step_width(self, step: int, demo_dim: int) -> int:
        """Features per step of the temporal-conv trial embedding (see ``_trial_steps``)."""
        if self.config.trial_conv_demo == "steps":
            return 2 * step + 1
        return step + 1 + int(self.config.use_trial_success) + demo_dim

    def _trial_steps(
        self,
        trial: Tensor,
        reward: Tensor,
        demo_steps: Tensor | None,
        demo_embedding: Tensor | None,
        batch: dict,
    ) -> Tensor:
        """The temporal-conv trial embedding's input (B, U, F), per ``trial_conv_demo``:
        ``steps``: [demo step, trial step, reward]; ``embedding`` (the original code's):
        [trial step, reward, success, demo embedding], the last two tiled over time, so the
        convolution sees what the trial did and whether it worked at every step."""
        if self.config.trial_conv_demo == "steps":
            return torch.cat([demo_steps, trial, reward[..., None]], -1)
        tiled = [batch[TRIAL_SUCCESS].reshape(-1, 1)] if self.config.use_trial_success else []
        if demo_embedding is not None:
            tiled.append(demo_embedding)
        steps = trial.shape[1]
        per_step = [trial, reward[..., None]]
        per_step += [t.to(trial.dtype)[:, None].expand(-1, steps, -1) for t in tiled]
        return torch.cat(per_step, -1)

    def _init_inputs(self, config: ContextualPolicyConfig, stats: dict) -> tuple[int, int]:
        """Config checks and the normalisers; returns (state dims seen, action dims)."""
        config.validate_features()
        self.config = config
        seen = config.state_dims or list(range(config.state_dim))
        self.register_buffer("state_index", torch.tensor(seen, dtype=torch.long), persistent=False)
        self.normalize_state = Normalizer(len(seen), _select(stats.get(STATE_KEY), seen))
        action_stats = RELATIVE_ACTION_STATS if config.relative_action_dims else ACTION_KEY
        self.normalize_action = Normalizer(config.action_dim, stats.get(action_stats))
        return len(seen), config.action_dim

    def _clamp(self, action: Tensor) -> Tensor:
        """Into the env's action box."""
        low = torch.as_tensor(self.config.action_low, dtype=action.dtype, device=action.device)
        high = torch.as_tensor(self.config.action_high, dtype=action.dtype, device=action.device)
        return torch.clamp(action, low, high)

    # -- what the networks see -------------------------------------------------------------
    def _observe(self, state: Tensor) -> Tensor:
        """The state dims the policy sees, normalised."""
        return self.normalize_state(state[..., self.state_index])

    def _steps(self, state: Tensor, images: Tensor | None, encoder) -> Tensor:
        """Per-step features (..., F): image keypoints (if a vision policy) and the state."""
        observed = self._observe(state)
        if encoder is None:
            return observed
        lead = images.shape[:-3]
        frames = images.reshape(-1, *images.shape[-3:])
        frames = frames.float() / 255.0 if frames.dtype == torch.uint8 else frames.float()
        keypoints = encoder(frames).reshape(*lead, -1)
        return torch.cat([keypoints, observed], dim=-1)

    # -- context ---------------------------------------------------------------------------
    def embed_context(self, batch: dict[str, Tensor]) -> Tensor:
        """(B, context_dim) from the conditioning demo (and trial); (B, 0) for BC."""
        cfg = self.config
        parts = []
        ref = batch[DEMO_STATE] if cfg.uses_demo else batch[STATE_KEY]
        images = cfg.image_key
        demo = demo_embedding = None
        if cfg.uses_demo:
            demo = self._steps(batch[DEMO_STATE], batch.get(f"demo.{images}"), self.episode_encoder)
            if cfg.demo_embedding == "last_state":
                demo_embedding = demo[:, -1]
            else:
                demo_embedding = self.demo_embedding(demo)
            parts.append(demo_embedding)
        if cfg.uses_trial:
            reward = batch[TRIAL_REWARD]
            if cfg.trial_embedding == "mean":
                trial = self._observe(batch[TRIAL_STATE])
                actions = self._head_action(batch[TRIAL_ACTION], batch[TRIAL_STATE])
                mask = batch.get(TRIAL_MASK)
                parts.append(self.trial_embedding(trial, actions, reward, mask))
            else:
                trial = self._steps(
                    batch[TRIAL_STATE], batch.get(f"trial.{images}"), self.episode_encoder
                )
                steps = self._trial_steps(trial, reward, demo, demo_embedding, batch)
                parts.append(self.trial_embedding(steps))
        if cfg.use_trial_success:
            parts.append(batch[TRIAL_SUCCESS].reshape(-1, 1).to(ref.dtype))
        if not parts:
            return ref.new_zeros(ref.shape[0], 0)
        return torch.cat(parts, dim=-1)

    def _head_action(self, action: Tensor, state: Tensor) -> Tensor:
        """An action in the head's space: normalised, offsets for ``relative_action_dims``."""
        dims = self.config.relative_action_dims
        if dims:
            action = action.clone()
            action[..., dims] -= state[..., dims]
        return self.normalize_action(action)

    def _world_action(self, head_action: Tensor, state: Tensor) -> Tensor:
        action = self.normalize_action.inverse(head_action)
        dims = self.config.relative_action_dims
        if dims:
            action[..., dims] += state[..., dims]
        return action

    def actor_features(
        self, state: Tensor, context: Tensor, images: Tensor | None = None
    ) -> Tensor:
        """The actor's last hidden layer (differentiable): what the head reads."""
        return self._features(state, context, images)

    def mean_action(self, features: Tensor, state: Tensor) -> Tensor:
        """The deterministic action in world units from ``actor_features`` (differentiable,
        not clamped): what fine-tuning a pre-trained policy's mean goes through."""
        return self._world_action(self.head.act(features, False), state)

    def _features(self, state: Tensor, context: Tensor, images: Tensor | None = None) -> Tensor:
        step = self._steps(state, images, self.frame_encoder)
        if step.dim() == 3:
            context = context[:, None].expand(-1, step.shape[1], -1)
        return self.actor(torch.cat([step, context], dim=-1))

    # -- training --------------------------------------------------------------------------
    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        context = self.embed_context(batch)
        features = self._features(batch[STATE_KEY], context, batch.get(self.config.image_key))
        target = self._head_action(batch[ACTION_KEY], batch[STATE_KEY])
        loss = self.head.loss(features, target).mean()
        return loss, {"loss": float(loss.detach())}

    # -- acting ----------------------------------------------------------------------------
    @torch.no_grad()
    def act(
        self,
        state: Tensor,
        context: Tensor,
        sample: bool | None = None,
        images: Tensor | None = None,
    ) -> Tensor:
        """Actions (N, A) for states (N, S) (and, for vision policies, the camera views
        (N, 3, 100, 100)) under precomputed contexts (N, C)."""
        sample = self.config.sample_actions if sample is None else sample
        head_action = self._head_act(state, context, sample, images)
        return self._clamp(self._world_action(head_action, state))

    def _head_act(self, state: Tensor, context: Tensor, sample: bool, images: Tensor | None):
        """The head's action (normalised; offsets for relative dims) for ``act``."""
        return self.head.act(self._features(state, context, images), sample)

    def reset(self) -> None:
        """Nothing to reset: the policy keeps no state between calls."""

    @torch.no_grad()
    def select_action(self, batch: dict[str, Tensor], **_) -> Tensor:
        """LeRobot's acting call: the batch carries the observation and (for policies that
        condition on them) the demo and trial; the context is embedded from the batch."""
        state = batch[STATE_KEY]
        if self.config.uses_demo or self.config.uses_trial:
            self._check_context(batch)
            context = self.embed_context(batch)
        else:
            context = state.new_zeros(state.shape[0], 0)
        return self.act(state, context, images=batch.get(self.config.image_key))

    def _check_context(self, batch: dict[str, Tensor]) -> None:
        """A clear error where a caller (stock ``lerobot-eval``) gives observations only."""
        needs = [DEMO_STATE] if self.config.uses_demo else []
        needs += [TRIAL_STATE] if self.config.uses_trial else []
        missing = [key for key in needs if key not in batch]
        if missing:
            context = "a demonstration and a trial" if self.config.uses_trial else "a demonstration"
            raise ValueError(
                f"{self.name} acts on {context} of the task, and the batch has no "
                f"{', '.join(missing)} (stock lerobot-eval gives observations only): evaluate "
                "it with `wtl eval`, which conditions it on the task's demo (and trial)"
            )

    def _save_pretrained(self, save_directory: Path, state_dict: dict | None = None) -> None:
        """config.json and model.safetensors (LeRobot's), and the processors beside them, so
        LeRobot's ``make_pre_post_processors(cfg, pretrained_path=...)`` loads them."""
        super()._save_pretrained(save_directory, state_dict=state_dict)
        for pipeline in make_contextual_pre_post_processors(self.config):
            pipeline.save_pretrained(save_directory)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict[str, Tensor], **kwargs) -> Tensor:
        return self.select_action(batch, **kwargs)[:, None]

    def get_optim_params(self) -> dict:
        return self.parameters()


def _select(stats: dict | None, dims: list[int]) -> dict | None:
    """Mean/std stats of the dims a policy sees."""
    if stats is None:
        return None
    return {k: np.asarray(stats[k]).reshape(-1)[dims] for k in ("mean", "std")}
