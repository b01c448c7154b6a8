"""LeRobot's per-episode statistics for numeric (non-image) features, computed faster.

``lerobot.datasets.compute_stats.compute_episode_stats`` builds a 5,000-bin histogram per
feature dimension and scans it once per quantile; for a 50-frame episode of state data that
is ~90% of the time it takes to write the episode. For a single batch (one episode) the
histogram quantiles depend only on which bin each sample falls in, so we sort the samples'
bin indices instead. The bin edges, the bin assignment (``np.histogram``'s rule) and the
interpolation are the same arithmetic as LeRobot's, so the numbers are the same;
tests/test_lerobot_io.py checks them against ``compute_episode_stats``.
"""

from __future__ import annotations

import math

import numpy as np

QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)  # lerobot's DEFAULT_QUANTILES
NUM_BINS = 5000  # lerobot's RunningQuantileStats default


def feature_stats(values: np.ndarray) -> dict[str, np.ndarray]:
    """Stats of one numeric feature over one episode: (T,) or (T, D) values."""
    keep_1d = values.ndim == 1
    batch = values.reshape(len(values), -1) if not keep_1d else values.reshape(-1, 1)
    batch = batch.astype(np.result_type(batch.dtype, np.float32), copy=False)
    count, dims = batch.shape
    if count < 2:
        raise ValueError("use lerobot's compute_episode_stats for episodes shorter than 2")
    mean = np.mean(batch, axis=0)
    mean_sq = np.mean(batch**2, axis=0)
    low = np.min(batch, axis=0)
    high = np.max(batch, axis=0)
    stats = {
        "min": low.copy(),
        "max": high.copy(),
        "mean": mean.copy(),
        "std": np.sqrt(np.maximum(0, mean_sq - mean**2)),
        "count": np.array([count]),
    }
    quantiles: list[list] = [[] for _ in QUANTILES]
    for d in range(dims):
        edges = np.linspace(low[d] - 1e-10, high[d] + 1e-10, NUM_BINS + 1)
        column = batch[:, d]
        bins = np.searchsorted(edges, column, side="right") - 1
        inside = (column >= edges[0]) & (column <= edges[-1])  # np.histogram drops the rest
        bins = np.sort(np.where(bins == NUM_BINS, NUM_BINS - 1, bins)[inside])
        for qi, q in enumerate(QUANTILES):
            quantiles[qi].append(_quantile(bins, edges, q * count))
    for q, values_q in zip(QUANTILES, quantiles, strict=True):
        stats[f"q{int(q * 100):02d}"] = np.array(values_q)
    if keep_1d:
        stats = {k: v if k == "count" else v.reshape(1) for k, v in stats.items()}
    return stats


def _quantile(sorted_bins: np.ndarray, edges: np.ndarray, target: float):
    """LeRobot's histogram quantile: first bin whose cumulative count reaches ``target``."""
    needed = math.ceil(target) if target > 0 else 0
    if needed == 0:
        return edges[0]
    if needed > len(sorted_bins):
        return edges[-1]
    idx = int(sorted_bins[needed - 1])
    if idx == 0:
        return edges[0]
    before = np.float64(np.searchsorted(sorted_bins, idx, side="left"))
    in_bin = np.float64(np.searchsorted(sorted_bins, idx, side="right")) - before
    fraction = (target - before) / in_bin
    return edges[idx] + fraction * (edges[idx + 1] - edges[idx])


def episode_stats(columns: dict[str, np.ndarray], features: dict[str, dict]) -> dict:
    """Drop-in for ``compute_episode_stats`` on episodes of numeric features."""
    length = len(next(iter(columns.values())))
    if length < 2 or any(features[k]["dtype"] in ("image", "video") for k in columns):
        from lerobot.datasets.compute_stats import compute_episode_stats

        return compute_episode_stats(columns, features)
    return {
        key: feature_stats(np.asarray(value))
        for key, value in columns.items()
        if features[key]["dtype"] not in ("string", "language")
    }
