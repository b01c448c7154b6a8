"""Context embeddings: how a demonstration (and a trial) become a vector.

- ``last_state`` (demo): the demo's last state, normalised (paper appendix C.1).
- ``mean`` (trial): an MLP on each transition (s_t, s_t+1, a_t, r_t), averaged over time
  (appendix C.1: the temporal convolution replaced by a mean).
- ``temporal_conv`` (demo, or demo + trial): per-step features concatenated on the feature
  axis, 1-D convolutions over time (kernel 10, valid, no bias, ReLU, LayerNorm), flatten, MLP
  (section 3.4 and the original code: widths 64, 32; FC 100 + ReLU + LayerNorm; linear out).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

from policies.blocks.mlp import mlp


class MeanTransitionEmbedding(nn.Module):
    def __init__(self, state_dim: int, action_dim: int, hidden: list[int], out_dim: int):
        super().__init__()
        self.net = mlp(2 * state_dim + action_dim + 1, hidden, out_dim)

    def forward(
        self, states: Tensor, actions: Tensor, rewards: Tensor, mask: Tensor | None = None
    ) -> Tensor:
        """states (B, T, S), actions (B, T, A), rewards (B, T) -> (B, out_dim).

        Averages over the T-1 transitions (s_t, s_t+1, a_t, r_t); ``mask`` (B, T) marks the
        valid steps of padded episodes (a transition is valid when both its steps are).
        """
        steps = torch.cat(
            [states[:, :-1], states[:, 1:], actions[:, :-1], rewards[:, :-1, None]], dim=-1
        )
        embedded = self.net(steps)
        if mask is None:
            return embedded.mean(dim=1)
        valid = (mask[:, :-1] & mask[:, 1:]).to(embedded.dtype)[..., None]
        return (embedded * valid).sum(1) / valid.sum(1).clamp(min=1.0)


class TemporalConvEmbedding(nn.Module):
    def __init__(
        self,
        in_dim: int,
        length: int,
        channels: tuple[int, ...] = (64, 32),
        kernel: int = 10,
        fc: int = 100,
        out_dim: int = 32,
    ):
        super().__init__()
        layers: list[nn.Module] = []
        width, steps = in_dim, length
        for size in channels:
            layers += [nn.Conv1d(width, size, kernel, bias=False), nn.ReLU()]
            width, steps = size, steps - kernel + 1
            layers.append(_ChannelLayerNorm(size))
        if steps < 1:
            raise ValueError(f"temporal_conv: {length} steps too short for {len(channels)} convs")
        self.conv = nn.Sequential(*layers)
        self.fc = nn.Sequential(
            nn.Flatten(),
            nn.Linear(width * steps, fc),
            nn.ReLU(),
            nn.LayerNorm(fc),
            nn.Linear(fc, out_dim),
        )

    def forward(self, sequence: Tensor) -> Tensor:
        """sequence (B, T, F) -> (B, out_dim)."""
        return self.fc(self.conv(sequence.transpose(1, 2)))


class _ChannelLayerNorm(nn.Module):
    """LayerNorm over the channels of a (B, C, T) tensor."""

    def __init__(self, channels: int):
        super().__init__()
        self.norm = nn.LayerNorm(channels)

    def forward(self, x: Tensor) -> Tensor:
        return self.norm(x.transpose(1, 2)).transpose(1, 2)
