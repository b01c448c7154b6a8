"""Intervals for meta-test results: a bootstrap over tasks and training seeds, paired
differences, and success-rate intervals that do not collapse at 0 or 1.

Results are a grid ``values[task, seed]`` (a cell: the mean of its ``repeats`` episodes):
every training seed's policy meets every task, so the two sources of randomness (which tasks
were drawn, which training runs) are crossed, not nested. A bootstrap replicate draws tasks
with replacement and, independently, seeds with replacement, and averages the resampled grid
(Owen's "pigeonhole" bootstrap, Ann. Appl. Stat. 2007; mildly conservative). Each seed is a
whole independent run of its method's chain (for WTL: pi_I's training, its trial dataset,
pi_II's training), so the seed level also carries the randomness of the trial dataset.

- Returns (the reacher): the percentile interval of the replicates.
- Success rates: the Wilson score interval at the effective sample size the bootstrap gives,
  ``n_eff = p (1 - p) / var*`` (Korn & Graubard 1998's design-effect binomial interval, with
  Wilson's score interval in place of Clopper-Pearson), capped at the number of episodes;
  where every episode agrees (p = 0 or 1, var* = 0) ``n_eff`` is the number of tasks. So
  40 successes out of 40 tasks give [0.912, 1], not [1, 1].
- Paired differences (``a - b`` on the same tasks and seeds): the percentile interval of the
  replicates of the mean difference; "a beats b" is claimed only where it excludes 0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

Z95 = 1.959963984540054  # the standard normal's 97.5% quantile
REPLICATES = 10_000
DECIMALS = 12  # far below any episode fraction, far above float rounding


def bootstrap_means(values: np.ndarray, replicates: int, rng: np.random.Generator) -> np.ndarray:
    """``replicates`` means of ``values[task, seed]`` resampled over tasks and seeds (crossed).

    The mean of a resampled grid is (1 / T S) sum_ij v[t_i, s_j] = c_t' V c_s / (T S) with
    the multinomial counts c_t, c_s of each draw, so no grid is materialised.
    """
    values = _grid(values)
    tasks, seeds = values.shape
    task_counts = rng.multinomial(tasks, np.full(tasks, 1 / tasks), size=replicates)
    seed_counts = rng.multinomial(seeds, np.full(seeds, 1 / seeds), size=replicates)
    means = np.einsum("bt,ts,bs->b", task_counts, values, seed_counts) / (tasks * seeds)
    # cells are fractions of episodes: rounding drops the float sums' last bits, so a mean
    # that is 0 in exact arithmetic is 0 (not 1e-17, which would "exclude 0")
    return np.round(means, DECIMALS)


def wilson_interval(p: float, n: float, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval for a rate ``p`` observed on ``n`` (possibly fractional)
    independent trials."""
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    # it contains p; at p = 0 or 1 rounding can put a bound a hair on the wrong side of it
    return max(0.0, min(p, float(centre - half))), min(1.0, max(p, float(centre + half)))


def interval(
    values: np.ndarray,
    metric: str,
    replicates: int,
    rng: np.random.Generator,
    repeats: int = 1,
) -> dict[str, Any]:
    """Mean and 95% interval of ``values[task, seed]``, each cell the mean of ``repeats``
    episodes (see the module docstring)."""
    values = _grid(values)
    mean = float(np.round(values.mean(), DECIMALS))  # as the bootstrap means (0.469, not ...01)
    means = bootstrap_means(values, replicates, rng)
    percentile = [float(q) for q in np.quantile(means, [0.025, 0.975])]
    out: dict[str, Any] = {"mean": mean, "ci95": percentile, "ci95_percentile": percentile}
    if metric == "success_rate":
        variance = float(means.var())
        n_eff = float(values.shape[0])
        if variance > 0 and 0 < mean < 1:
            n_eff = min(mean * (1 - mean) / variance, float(values.size * repeats))
        out["ci95"] = list(wilson_interval(mean, n_eff))
        out["n_eff"] = n_eff
    return out


def paired_difference(
    a: np.ndarray, b: np.ndarray, replicates: int, rng: np.random.Generator
) -> dict[str, Any]:
    """Mean of ``a - b`` (the same tasks and seeds) and its percentile 95% interval."""
    a, b = _grid(a), _grid(b)
    if a.shape != b.shape:
        raise ValueError(
            f"a paired difference needs the same tasks and seeds: {a.shape} vs {b.shape}"
        )
    diff = a - b
    means = bootstrap_means(diff, replicates, rng)
    lo, hi = (float(q) for q in np.quantile(means, [0.025, 0.975]))
    return {
        "mean": float(np.round(diff.mean(), DECIMALS)),
        "ci95": [lo, hi],
        "excludes_zero": bool(lo > 0 or hi < 0),
        "n_tasks": int(diff.shape[0]),
        "n_seeds": int(diff.shape[1]),
    }


def _grid(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 1:
        values = values[:, None]
    if values.ndim != 2 or values.size == 0:
        raise ValueError(f"expected a (tasks, seeds) grid of values, got shape {values.shape}")
    return values
