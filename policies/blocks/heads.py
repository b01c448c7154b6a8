"""Action heads: what the actor network's last features become.

- ``mse``: a deterministic action, trained by mean squared error (the reacher's BC, MIL, pi_II).
- ``gaussian``: a diagonal Gaussian with a learned, state-independent std (the reacher's pi_I);
  the paper calls it a one-component MDN.
- ``mdn``: a mixture of K Gaussians (Bishop 1994) with state-independent scales (softplus +
  1e-4), as in the paper's gripper models. The deterministic action is the mean of the most
  probable component.

Every head works in normalised action space; ``loss`` is the per-row negative log-likelihood
(or squared error), ``act`` returns an action (sampled if asked).
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn
from torch.nn import functional as F

LOG_2PI = math.log(2 * math.pi)


class MSEHead(nn.Module):
    def __init__(self, in_dim: int, action_dim: int):
        super().__init__()
        self.linear = nn.Linear(in_dim, action_dim)

    def loss(self, features: Tensor, action: Tensor) -> Tensor:
        return ((self.linear(features) - action) ** 2).sum(-1)

    def act(self, features: Tensor, sample: bool = False) -> Tensor:
        return self.linear(features)


class GaussianHead(nn.Module):
    def __init__(self, in_dim: int, action_dim: int, init_log_std: float = 0.0):
        super().__init__()
        self.mean = nn.Linear(in_dim, action_dim)
        self.log_std = nn.Parameter(torch.full((action_dim,), init_log_std))

    def log_prob(self, features: Tensor, action: Tensor) -> Tensor:
        z = (action - self.mean(features)) / self.log_std.exp()
        return (-0.5 * z**2 - self.log_std - 0.5 * LOG_2PI).sum(-1)

    def loss(self, features: Tensor, action: Tensor) -> Tensor:
        return -self.log_prob(features, action)

    def act(self, features: Tensor, sample: bool = False) -> Tensor:
        mean = self.mean(features)
        if not sample:
            return mean
        return mean + self.log_std.exp() * torch.randn_like(mean)


class MDNHead(nn.Module):
    def __init__(self, in_dim: int, action_dim: int, components: int):
        super().__init__()
        self.k, self.action_dim = components, action_dim
        self.linear = nn.Linear(in_dim, components * (1 + action_dim))
        self.raw_scale = nn.Parameter(torch.zeros(components, action_dim))

    def mixture(self, features: Tensor) -> tuple[Tensor, Tensor, Tensor]:
        out = self.linear(features)
        logits = out[..., : self.k]
        means = out[..., self.k :].reshape(*out.shape[:-1], self.k, self.action_dim)
        scales = F.softplus(self.raw_scale) + 1e-4
        return logits, means, scales.expand_as(means)

    def log_prob(self, features: Tensor, action: Tensor) -> Tensor:
        logits, means, scales = self.mixture(features)
        return mixture_log_prob(logits, means, scales, action)

    def loss(self, features: Tensor, action: Tensor) -> Tensor:
        return -self.log_prob(features, action)

    def act(self, features: Tensor, sample: bool = False) -> Tensor:
        logits, means, scales = self.mixture(features)
        if sample:
            index = torch.distributions.Categorical(logits=logits).sample()
        else:
            index = logits.argmax(-1)
        pick = index[..., None, None].expand(*index.shape, 1, self.action_dim)
        mean = means.gather(-2, pick).squeeze(-2)
        if not sample:
            return mean
        scale = scales.gather(-2, pick).squeeze(-2)
        return mean + scale * torch.randn_like(mean)


def mixture_log_prob(logits: Tensor, means: Tensor, scales: Tensor, x: Tensor) -> Tensor:
    """log sum_k pi_k N(x; mu_k, diag(sigma_k^2)); logits (..., K), means/scales (..., K, D)."""
    z = (x.unsqueeze(-2) - means) / scales
    component = (-0.5 * z**2 - scales.log() - 0.5 * LOG_2PI).sum(-1)
    return torch.logsumexp(F.log_softmax(logits, -1) + component, dim=-1)


def make_head(kind: str, in_dim: int, action_dim: int, components: int = 1) -> nn.Module:
    if kind == "mse":
        return MSEHead(in_dim, action_dim)
    if kind == "gaussian":
        return GaussianHead(in_dim, action_dim)
    if kind == "mdn":
        return MDNHead(in_dim, action_dim, components)
    raise ValueError(f"head: unknown kind {kind!r}; one of mse, gaussian, mdn")
