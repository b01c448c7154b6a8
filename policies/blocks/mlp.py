"""Fully connected stacks."""

from __future__ import annotations

from torch import nn


def mlp(
    in_dim: int,
    hidden: list[int] | tuple[int, ...],
    out_dim: int | None = None,
    layer_norm: bool = False,
) -> nn.Sequential:
    """Linear + ReLU (+ LayerNorm) per hidden layer; a final linear layer if ``out_dim``."""
    layers: list[nn.Module] = []
    width = in_dim
    for size in hidden:
        layers += [nn.Linear(width, size), nn.ReLU()]
        if layer_norm:
            layers.append(nn.LayerNorm(size))
        width = size
    if out_dim is not None:
        layers.append(nn.Linear(width, out_dim))
    return nn.Sequential(*layers)


def output_width(hidden: list[int] | tuple[int, ...], in_dim: int) -> int:
    return hidden[-1] if hidden else in_dim
