"""Intervals: the crossed bootstrap against hand-checked cases, Wilson at the boundary, paired
differences, and normalisation statistics that see meta-train episodes only."""

import numpy as np
import pytest

from pipeline.statistics import (
    bootstrap_means,
    interval,
    paired_difference,
    wilson_interval,
)


def test_bootstrap_of_two_tasks_is_the_hand_computed_distribution():
    # tasks [0, 1], one seed: a replicate's mean is 0, 0.5 or 1 with probabilities 1/4, 1/2, 1/4
    means = bootstrap_means(np.array([[0.0], [1.0]]), 40_000, np.random.default_rng(0))
    shares = [np.mean(means == v) for v in (0.0, 0.5, 1.0)]
    np.testing.assert_allclose(shares, [0.25, 0.5, 0.25], atol=0.01)
    row = interval(np.array([0.0, 1.0]), "return", 40_000, np.random.default_rng(0))
    assert row["mean"] == 0.5 and row["ci95"] == [0.0, 1.0]


def test_crossed_bootstrap_variance_is_the_sum_of_task_and_seed_variances():
    # grid v[t, s] = t + s: row means vary (task effect), column means vary (seed effect);
    # the pigeonhole bootstrap's variance is var_rows / T + var_cols / S (no interaction)
    values = np.array([[0.0, 1.0], [1.0, 2.0]])
    means = bootstrap_means(values, 200_000, np.random.default_rng(1))
    expected = 0.25 / 2 + 0.25 / 2
    assert means.var() == pytest.approx(expected, rel=0.02)
    # resampling tasks alone (a nested bootstrap of seeds within tasks would also miss the
    # shared seed effect): half the variance
    rows = bootstrap_means(values.mean(axis=1, keepdims=True), 200_000, np.random.default_rng(1))
    assert rows.var() == pytest.approx(0.25 / 2, rel=0.02)


def test_success_interval_does_not_collapse_when_every_task_succeeds():
    assert wilson_interval(1.0, 40) == pytest.approx((40 / (40 + 1.959963984540054**2), 1.0))
    row = interval(np.ones((40, 3)), "success_rate", 2000, np.random.default_rng(0))
    assert row["n_eff"] == 40 and row["ci95"][0] == pytest.approx(0.9124, abs=1e-4)
    assert row["ci95_percentile"] == [1.0, 1.0]  # what a plain bootstrap would report
    row = interval(np.zeros((40, 3)), "success_rate", 2000, np.random.default_rng(0))
    assert row["ci95"][0] == 0.0 and 0.08 < row["ci95"][1] < 0.09
    for n in range(1, 200):  # the interval holds the rate itself, whatever the rounding
        for p in (0.0, 1.0, 1 / 3):
            lo, hi = wilson_interval(p, n)
            assert lo <= p <= hi
    # inside (0, 1) the interval follows the bootstrap's spread
    rng = np.random.default_rng(2)
    values = (rng.random((40, 3)) < 0.6).astype(float)
    row = interval(values, "success_rate", 20_000, rng)
    lo, hi = row["ci95_percentile"]
    assert row["ci95"][0] == pytest.approx(lo, abs=0.03) and row["ci95"][1] == pytest.approx(
        hi, abs=0.03
    )


def test_paired_difference_excludes_zero_only_when_one_method_dominates():
    rng = np.random.default_rng(3)
    better = (rng.random((40, 3)) < 0.8).astype(float)
    worse = (rng.random((40, 3)) < 0.3).astype(float)
    row = paired_difference(better, worse, 5000, rng)
    assert row["excludes_zero"] and row["ci95"][0] > 0
    same = paired_difference(better, better, 5000, rng)
    assert same["mean"] == 0 and same["ci95"] == [0.0, 0.0] and not same["excludes_zero"]
    # two methods drawn from one distribution: no difference claimed
    twin = (rng.random((40, 3)) < 0.8).astype(float)
    assert not paired_difference(better, twin, 5000, rng)["excludes_zero"]
    with pytest.raises(ValueError, match="same tasks and seeds"):
        paired_difference(better, better[:, :2], 10, rng)


def test_a_difference_that_is_zero_in_exact_arithmetic_is_not_claimed():
    # equal rates reached by other float sums (0.3 against 0.1 + 0.2): every cell of a - b
    # is -5.6e-17, which without rounding gave an interval [-5.6e-17, -5.6e-17] that
    # "excluded 0"
    a, b = np.full((40, 5), 0.3), np.full((40, 5), 0.1) + 0.2
    row = paired_difference(a, b, 2000, np.random.default_rng(0))
    assert row["ci95"] == [0.0, 0.0] and not row["excludes_zero"]
    # a cell of 5 repeats (0.6 - 0.4 = 0.19999999999999996) beside its negative: replicates
    # that draw each once are 0 exactly
    means = bootstrap_means(np.array([[0.6 - 0.4], [0.2 - 0.4]]), 4000, np.random.default_rng(1))
    assert np.mean(means == 0.0) == pytest.approx(0.5, abs=0.03)


def test_normalisation_statistics_see_meta_train_episodes_only(smoke_demos):
    from pipeline.episode_bank import load_episode_bank
    from pipeline.stages.train_policy import normalisation_stats

    _, _, root = smoke_demos
    bank = load_episode_bank(root, ("task_id",))
    config = {"relative_action_dims": [0]}
    before = normalisation_stats(bank, config)
    held_out = [e for t in bank.tasks if t.split != "meta_train" for e in t.episodes]
    bank.states[held_out] += 100.0
    bank.actions[held_out] *= -3.0
    assert normalisation_stats(bank, config) == before
    bank.states[bank.tasks_in("meta_train")[0].episodes[0]] += 100.0
    assert normalisation_stats(bank, config) != before
