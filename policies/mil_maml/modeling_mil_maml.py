"""MAML meta-imitation as a LeRobot policy (torch.func: functional_call, grad, vmap).

The "context" of a task is its adapted weights, flattened to one row per task: computed once
from the demonstration (``embed_context``: the inner steps, per task in parallel with vmap)
and reused at every step, so the pipeline's conditioning and acting code serve it unchanged.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn
from torch.func import functional_call, grad, vmap

from policies.blocks.heads import make_head
from policies.blocks.mlp import mlp, output_width
from policies.contextual.configuration_contextual import ACTION_KEY, STATE_KEY
from policies.contextual.modeling_contextual import DEMO_ACTION, DEMO_STATE, ContextualPolicy
from policies.mil_maml.configuration_mil_maml import MAMLMILConfig


class AdaptedNetwork(nn.Module):
    """What the inner steps adapt -- the bias transformation, the actor and the acting head --
    and the inner loss's own head (two-head), which they leave as it is."""

    def __init__(self, config: MAMLMILConfig, state_dim: int):
        super().__init__()
        in_dim = state_dim + config.bias_transform_dim
        self.bias_transform = nn.Parameter(torch.zeros(config.bias_transform_dim))
        self.actor = mlp(in_dim, config.hidden_dims, layer_norm=config.layer_norm)
        width = output_width(config.hidden_dims, in_dim)
        a, k = config.action_dim, config.mdn_components
        self.head = make_head(config.head, width, a, k)
        self.inner_head = make_head(config.head, width, a, k) if config.two_head else None

    def forward(
        self, state: Tensor, action: Tensor | None = None, inner: bool = False, sample=False
    ) -> Tensor:
        """Per-row loss if ``action`` is given (the inner head's if ``inner``), else actions."""
        bias = self.bias_transform.expand(*state.shape[:-1], -1)
        features = self.actor(torch.cat([state, bias], dim=-1))
        head = self.inner_head if inner and self.inner_head is not None else self.head
        if action is None:
            return head.act(features, sample)
        return head.loss(features, action)


class MAMLMILPolicy(ContextualPolicy):
    config_class = MAMLMILConfig
    name = "wtl_mil_maml"

    def _build_networks(self, config: MAMLMILConfig, state_dim: int, _action_dim: int) -> None:
        """The adapted network instead of embeddings: a task's context is its weights."""
        self.network = AdaptedNetwork(config, state_dim)
        self._adapted = [
            (name, p.shape)
            for name, p in self.network.named_parameters()
            if not name.startswith("inner_head.")
        ]
        self.context_dim = sum(math.prod(shape) for _, shape in self._adapted)

    # -- the inner loop ---------------------------------------------------------------------
    def initial_weights(self) -> dict[str, Tensor]:
        return {name: p for name, p in self.network.named_parameters() if name in self._names}

    @property
    def _names(self) -> set[str]:
        return {name for name, _ in self._adapted}

    def adapt(self, demo_states: Tensor, demo_actions: Tensor) -> dict[str, Tensor]:
        """The weights after the inner steps on each task's demo: (B, ...) per weight.

        ``demo_states`` (B, T, S) raw, ``demo_actions`` (B, T, A) raw.
        """
        cfg = self.config
        states = self._observe(demo_states)
        actions = self._head_action(demo_actions, demo_states)

        def demo_loss(weights, s, a):
            loss = functional_call(self.network, weights, (s, a), {"inner": True}).mean()
            return cfg.loss_scale * loss

        def one_task(s, a):
            weights = self.initial_weights()
            for _ in range(cfg.inner_steps):
                grads = grad(demo_loss)(weights, s, a)
                weights = {
                    n: w - cfg.inner_lr * grads[n].clamp(-cfg.inner_grad_clip, cfg.inner_grad_clip)
                    for n, w in weights.items()
                }
            return weights

        return vmap(one_task)(states, actions)

    def _flatten(self, weights: dict[str, Tensor]) -> Tensor:
        rows = next(iter(weights.values())).shape[0]
        return torch.cat([weights[n].reshape(rows, -1) for n, _ in self._adapted], dim=-1)

    def _unflatten(self, row: Tensor) -> dict[str, Tensor]:
        out, start = {}, 0
        for name, shape in self._adapted:
            size = math.prod(shape)
            out[name] = row[start : start + size].reshape(shape)
            start += size
        return out

    # -- the policy interface ---------------------------------------------------------------
    def embed_context(self, batch: dict[str, Tensor]) -> Tensor:
        """(B, context_dim): each task's adapted weights, flattened."""
        return self._flatten(self.adapt(batch[DEMO_STATE], batch[DEMO_ACTION]))

    def forward(self, batch: dict[str, Tensor]) -> tuple[Tensor, dict]:
        """The MAML outer loss: adapted on the conditioning demo, imitate the target demo."""
        context = self.embed_context(batch)
        states = self._observe(batch[STATE_KEY])
        actions = self._head_action(batch[ACTION_KEY], batch[STATE_KEY])

        def task_loss(row, s, a):
            return functional_call(self.network, self._unflatten(row), (s, a)).mean()

        loss = self.config.loss_scale * vmap(task_loss)(context, states, actions).mean()
        return loss, {"loss": float(loss.detach())}

    def _head_act(self, state: Tensor, context: Tensor, sample: bool, images: Tensor | None):
        """Each row's action under its own adapted weights (context rows: (N, P))."""
        observed = self._observe(state)

        def one(row, s):
            weights = self._unflatten(row)
            return functional_call(self.network, weights, (s[None],), {"sample": sample})[0]

        return vmap(one, randomness="different")(context, observed)
