"""Turning episodes into the context inputs a policy's architecture takes.

The same function serves meta-training (random Algorithm 3 subsampling, pass an ``rng``) and
acting (deterministic subsampling, ``rng=None``), so the two cannot drift apart. Episodes come
as padded numpy arrays with their lengths (gripper episodes end early on success).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor

from policies.blocks.subsample import subsample_batch
from policies.contextual.configuration_contextual import ContextualPolicyConfig
from policies.contextual.episodes import PaddedEpisodes
from policies.contextual.modeling_contextual import (
    DEMO_ACTION,
    DEMO_STATE,
    TRIAL_ACTION,
    TRIAL_MASK,
    TRIAL_REWARD,
    TRIAL_STATE,
    TRIAL_SUCCESS,
)


def _gather(array: np.ndarray, index: np.ndarray) -> np.ndarray:
    """array (B, T, ...) at per-row step indices (B, U) -> (B, U, ...)."""
    return array[np.arange(len(array))[:, None], index]


def demo_context(
    config: ContextualPolicyConfig,
    demos: PaddedEpisodes,
    rng: np.random.Generator | None = None,
) -> dict[str, np.ndarray]:
    """The conditioning demos' inputs: their states at the embedding's steps, their camera
    views for vision policies, their actions for the MAML policy (its inner step imitates
    the demo): the actions the demonstrator showed, in its own body."""
    if config.demo_embedding == "none":
        return {}
    if config.demo_embedding == "last_state":
        index = (np.asarray(demos.lengths) - 1)[:, None]
    else:
        index = subsample_batch(demos.lengths, config.subsample_length, rng)
    out = {DEMO_STATE: _gather(demos.states, index)}
    if config.demo_embedding == "gradient":
        out[DEMO_ACTION] = _gather(demos.shown_actions, index)
    if config.uses_images:
        out[f"demo.{config.image_key}"] = _gather(_required(demos.images, "demo"), index)
    return out


def trial_context(
    config: ContextualPolicyConfig,
    trials: PaddedEpisodes,
    rng: np.random.Generator | None = None,
) -> dict[str, np.ndarray]:
    """The trials' inputs; the policy embeds a trial together with its demo's context (from
    ``demo_context``), so a trial is always passed beside its demo."""
    out: dict[str, np.ndarray] = {}
    if config.trial_embedding == "mean":
        # all transitions; the mean embedding is order-free and masks the padding
        steps = np.arange(trials.states.shape[1])[None, :]
        out.update(
            {
                TRIAL_STATE: trials.states,
                TRIAL_ACTION: trials.actions,
                TRIAL_REWARD: trials.rewards,
                TRIAL_MASK: steps < np.asarray(trials.lengths)[:, None],
            }
        )
    elif config.trial_embedding == "temporal_conv":
        index = subsample_batch(trials.lengths, config.subsample_length, rng)
        out.update(
            {
                TRIAL_STATE: _gather(trials.states, index),
                TRIAL_ACTION: _gather(trials.actions, index),
                TRIAL_REWARD: _gather(trials.rewards, index),
            }
        )
        if config.uses_images:
            out[f"trial.{config.image_key}"] = _gather(_required(trials.images, "trial"), index)
    if config.use_trial_success:
        out[TRIAL_SUCCESS] = np.where(np.asarray(trials.success, dtype=bool), 1.0, -1.0)
    return out


def _required(images: np.ndarray | None, which: str) -> np.ndarray:
    if images is None:
        raise ValueError(f"a vision policy needs the {which} episodes' camera views (images)")
    return images


def to_tensors(batch: dict[str, np.ndarray], device: str | torch.device) -> dict[str, Tensor]:
    """Model inputs as tensors; keys starting with ``_`` (samplers' bookkeeping, e.g. which
    episodes were drawn) are not model inputs and are left out."""
    out = {}
    for key, value in batch.items():
        if key.startswith("_"):
            continue
        value = np.asarray(value)
        # camera views stay uint8 until the policy (4x less to move to the device)
        if value.dtype == bool:
            dtype = torch.bool
        else:
            dtype = torch.uint8 if value.dtype == np.uint8 else torch.float32
        out[key] = torch.as_tensor(value, dtype=dtype, device=device)
    return out
