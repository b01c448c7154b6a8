"""Mean/std normalisation from a dataset's stats.json, kept as buffers in the checkpoint."""

from __future__ import annotations

import numpy as np
import torch
from torch import Tensor, nn


class Normalizer(nn.Module):
    def __init__(self, dim: int, stats: dict | None = None, eps: float = 1e-6):
        super().__init__()
        mean = np.zeros(dim, dtype=np.float32)
        std = np.ones(dim, dtype=np.float32)
        if stats is not None:
            mean = np.asarray(stats["mean"], dtype=np.float32).reshape(dim)
            std = np.asarray(stats["std"], dtype=np.float32).reshape(dim)
        self.register_buffer("mean", torch.from_numpy(mean))
        self.register_buffer("std", torch.from_numpy(np.maximum(std, eps)))

    def forward(self, x: Tensor) -> Tensor:
        return (x - self.mean) / self.std

    def inverse(self, x: Tensor) -> Tensor:
        return x * self.std + self.mean
