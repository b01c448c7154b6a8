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


def _edge(i: np.ndarray, start: np.ndarray, step: np.ndarray, stop: np.ndarray) -> np.ndarray:
    """np.linspace(start, stop, NUM_BINS + 1)[i], elementwise, with linspace's arithmetic."""
    values = i.astype(start.dtype) * step + start
    return np.where(i >= NUM_BINS, stop, values)


def _batched_feature_stats(values: np.ndarray) -> list[dict[str, np.ndarray]]:
    """``feature_stats`` for E episodes of equal length at once: values (E, T) or (E, T, D)."""
    keep_1d = values.ndim == 2
    x = values[..., None] if keep_1d else values.reshape(*values.shape[:2], -1)
    x = x.astype(np.result_type(x.dtype, np.float32), copy=False)
    n_eps, count, _ = x.shape
    mean = np.mean(x, axis=1)
    mean_sq = np.mean(x**2, axis=1)
    low, high = np.min(x, axis=1), np.max(x, axis=1)
    start, stop = low - 1e-10, high + 1e-10
    step = (stop - start) / NUM_BINS
    s, st, e = start[:, None], step[:, None], stop[:, None]  # broadcast over time
    # np.histogram's bin of x: the largest b with edge(b) <= x (searchsorted 'right' - 1).
    # Bisection on the computed edges: exact even where rounding makes runs of equal edges.
    lo = np.full(x.shape, -1, dtype=np.int64)  # edge(lo) <= x, or lo = -1
    hi = np.full(x.shape, NUM_BINS + 1, dtype=np.int64)  # edge(hi) > x, or past the end
    while True:
        open_ = hi - lo > 1
        if not open_.any():
            break
        mid = (lo + hi) // 2
        below = _edge(np.clip(mid, 0, NUM_BINS), s, st, e) <= x
        lo = np.where(open_ & below, mid, lo)
        hi = np.where(open_ & ~below, mid, hi)
    bins = lo
    inside = (x >= s) & (x <= e)
    bins = np.where(bins == NUM_BINS, NUM_BINS - 1, bins)
    bins = np.sort(np.where(inside, bins, NUM_BINS + 1), axis=1)  # outside ones sort last
    valid = inside.sum(axis=1)
    out = {
        "min": low,
        "max": high,
        "mean": mean,
        "std": np.sqrt(np.maximum(0, mean_sq - mean**2)),
    }
    for q in QUANTILES:
        target = q * count
        needed = math.ceil(target) if target > 0 else 0
        first, last = _edge(np.zeros_like(bins[:, 0]), start, step, stop), stop
        if needed == 0:
            out[f"q{int(q * 100):02d}"] = first.astype(np.float64)
            continue
        idx = bins[:, needed - 1]
        before = (bins < idx[:, None]).sum(axis=1).astype(np.float64)
        in_bin = (bins == idx[:, None]).sum(axis=1).astype(np.float64)
        safe = np.clip(idx, 0, NUM_BINS - 1)
        lo = _edge(safe, start, step, stop)
        with np.errstate(divide="ignore", invalid="ignore"):
            value = lo + ((target - before) / in_bin) * (_edge(safe + 1, start, step, stop) - lo)
        value = np.where(idx == 0, first, value)
        value = np.where(needed > valid, last, value)
        out[f"q{int(q * 100):02d}"] = value
    counts = np.array([count])
    per_episode = []
    for i in range(n_eps):
        stats = {k: v[i] for k, v in out.items()}
        if keep_1d:
            stats = {k: v.reshape(1) for k, v in stats.items()}
        stats["count"] = counts.copy()
        per_episode.append(stats)
    return per_episode


def many_episode_stats(episodes: list[dict[str, np.ndarray]], features: dict) -> list[dict]:
    """``episode_stats`` for many episodes, vectorised over episodes of equal length."""
    out: list[dict | None] = [None] * len(episodes)
    by_length: dict[int, list[int]] = {}
    for i, columns in enumerate(episodes):
        by_length.setdefault(len(next(iter(columns.values()))), []).append(i)
    for length, members in by_length.items():
        if length < 2:
            for i in members:
                out[i] = episode_stats(episodes[i], features)
            continue
        for i in members:
            out[i] = {}
        for key, spec in features.items():
            if key not in episodes[members[0]] or spec["dtype"] in ("string", "language"):
                continue
            if spec["dtype"] in ("image", "video"):
                raise ValueError(f"{key}: image stats need lerobot's compute_episode_stats")
            stacked = np.stack([np.asarray(episodes[i][key]) for i in members])
            for i, stats in zip(members, _batched_feature_stats(stacked), strict=True):
                out[i][key] = stats
    return out
