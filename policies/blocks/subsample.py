"""Episode subsampling (paper Algorithm 3).

Training: keep the first and last step, draw the other U - 2 uniformly with replacement from the
interior steps, sort. Test time, deterministic and also keeping the first and last step: for
T <= U the original code's choice, sort(arange(U) mod T) (every step, the first ones once
more); for T > U, U steps evenly spaced from the first to the last (the original code's
choice, arange(U), would never show the end of a long trial).
"""

from __future__ import annotations

import numpy as np


def subsample_indices(
    length: int, size: int = 40, rng: np.random.Generator | None = None
) -> np.ndarray:
    """``size`` sorted step indices into an episode of ``length`` steps."""
    if length < 1:
        raise ValueError("cannot subsample an empty episode")
    if rng is None:
        return subsample_batch(np.array([length]), size)[0]
    if length <= 2:
        return np.sort(rng.integers(0, length, size=size))
    interior = rng.integers(1, length - 1, size=size - 2)
    return np.sort(np.concatenate([[0], interior, [length - 1]]))


def subsample_batch(
    lengths: np.ndarray, size: int, rng: np.random.Generator | None = None
) -> np.ndarray:
    """(B, size) indices, one row per episode (vectorised over the batch)."""
    lengths = np.asarray(lengths)
    if rng is None:
        short = np.sort(np.arange(size)[None, :] % lengths[:, None], axis=1)
        return np.where(lengths[:, None] <= size, short, evenly_spaced(lengths, size))
    u = rng.random((len(lengths), size - 2))
    interior = 1 + np.floor(u * np.maximum(lengths[:, None] - 2, 1)).astype(np.int64)
    interior = np.minimum(interior, np.maximum(lengths[:, None] - 2, 0))
    first = np.zeros((len(lengths), 1), dtype=np.int64)
    last = (lengths - 1)[:, None]
    return np.sort(np.concatenate([first, interior, last], axis=1), axis=1)


def evenly_spaced(lengths: np.ndarray, size: int) -> np.ndarray:
    """(B, size) indices from the first step to the last, evenly spaced, rounded."""
    lengths = np.asarray(lengths)
    return np.rint(np.linspace(0.0, 1.0, size)[None, :] * (lengths[:, None] - 1)).astype(np.int64)
