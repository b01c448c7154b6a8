"""The vision network of the paper's gripper policies (Figure 3; facts in wtl-reference.md).

A small CNN -- 3x3 convolutions with layer normalisation and ReLU -- ending in a spatial
softmax that turns each feature map into the expected image position of its activation: 2-D
keypoints in [-1, 1] (Levine et al., 2016). The policy network and the embedding network each
have their own encoder (separate weights).
"""

from __future__ import annotations

import torch
from torch import Tensor, nn


class SpatialSoftmax(nn.Module):
    """(B, C, H, W) feature maps -> (B, 2C) keypoints: per map, the softmax-weighted mean
    (x, y), x left to right and y top to bottom, both in [-1, 1]."""

    def __init__(self, learn_temperature: bool = True):
        super().__init__()
        self.log_temperature = nn.Parameter(torch.zeros(()), requires_grad=learn_temperature)

    def forward(self, features: Tensor) -> Tensor:
        b, c, h, w = features.shape
        weights = torch.softmax(features.reshape(b, c, h * w) / self.log_temperature.exp(), dim=-1)
        ys, xs = torch.meshgrid(
            torch.linspace(-1, 1, h, device=features.device),
            torch.linspace(-1, 1, w, device=features.device),
            indexing="ij",
        )
        x = (weights * xs.reshape(1, 1, -1)).sum(-1)
        y = (weights * ys.reshape(1, 1, -1)).sum(-1)
        return torch.stack([x, y], dim=-1).reshape(b, 2 * c)


class VisionEncoder(nn.Module):
    """(B, 3, H, W) images in [0, 1] -> (B, 2 * keypoints) spatial-softmax keypoints.

    Defaults follow the original code: 5 conv layers, 3x3, 32 channels, strides 2, 2, 1, 1, 1,
    valid padding, layer norm then ReLU; a 1x1 conv to ``keypoints`` maps."""

    def __init__(
        self, channels: int = 32, strides: tuple[int, ...] = (2, 2, 1, 1, 1), keypoints: int = 32
    ):
        super().__init__()
        layers: list[nn.Module] = []
        in_channels = 3
        for stride in strides:
            layers += [
                nn.Conv2d(in_channels, channels, 3, stride=stride),
                nn.GroupNorm(1, channels),  # layer norm over (C, H, W)
                nn.ReLU(),
            ]
            in_channels = channels
        layers.append(nn.Conv2d(channels, keypoints, 1))
        self.net = nn.Sequential(*layers)
        self.softmax = SpatialSoftmax()
        self.output_dim = 2 * keypoints

    def forward(self, images: Tensor) -> Tensor:
        return self.softmax(self.net(images))
