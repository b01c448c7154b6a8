"""Seed streams: no episode a policy is conditioned on shares a seed with one it is scored on."""

import itertools

import numpy as np
import pytest

from pipeline.meta_test import protocol_seeds
from pipeline.seeds import RESET_STREAMS, STREAMS, small_seed, stream_seed


def test_reset_seeds_of_different_streams_or_keys_never_collide():
    keys = {
        "demo": itertools.product([0, 1], range(50), range(3), range(2)),
        "trial": itertools.product([0, 1], range(3), range(50), range(2)),
        "meta_test_trial": itertools.product([0, 1], range(50)),
        "meta_test_final": itertools.product([0, 1], range(50)),
        "curve_trial": itertools.product([0, 1], range(50)),
        "curve_final": itertools.product([0, 1], range(50)),
        "bc_sac_eval": itertools.product([0, 1], range(50), range(10)),
    }
    assert set(keys) == set(RESET_STREAMS)
    seeds = [stream_seed(stream, *k) for stream, ks in keys.items() for k in ks]
    assert len(seeds) == len(set(seeds))  # one-to-one, not merely unlikely to collide
    # the case that collided before: a task's final meta-test episode and its second demo
    assert stream_seed("meta_test_final", 0, 7) != stream_seed("demo", 0, 7, 1, 0)
    # the same keys in another stream, and key tuples of another length, differ too
    assert stream_seed("demo", 0, 7, 1) != stream_seed("demo", 0, 7, 1, 0)
    assert len({stream_seed(s, 0, 0) for s in STREAMS}) == len(STREAMS)


def test_seeds_are_valid_for_gymnasium_numpy_and_torch():
    import gymnasium as gym

    import env  # noqa: F401
    from env.reacher import ReacherTask

    e, task = gym.make("wtl/Reacher-v0"), {"task": ReacherTask(0, (True, False))}
    a, _ = e.reset(seed=stream_seed("demo", 0, 3, 1, 0), options=task)
    b, _ = e.reset(seed=stream_seed("demo", 0, 3, 1, 0), options=task)
    c, _ = e.reset(seed=stream_seed("meta_test_final", 0, 3), options=task)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[4:8], c[4:8])  # another seed, other target positions
    assert 0 <= small_seed("training", 3) < 2**31
    with pytest.raises(ValueError, match="unknown seed stream"):
        stream_seed("demos", 0)
    with pytest.raises(ValueError, match="keys must be"):
        stream_seed("demo", -1)


def test_protocol_and_curve_seeds_are_disjoint_from_each_other():
    tasks = range(40)
    final, curve = protocol_seeds(0, tasks), protocol_seeds(0, tasks, snapshot_step=100)
    resets = final.final + final.trial + curve.final + curve.trial
    assert len(set(resets)) == len(resets)
    # pi_I's sampling differs per policy seed and snapshot
    assert protocol_seeds(0, tasks, 1).actions != final.actions != curve.actions


def test_repeated_meta_test_runs_have_seeds_of_their_own():
    """A rollouts stage's ``repeats``: repeat 0 is the protocol's seeds; no two repeats, nor a
    repeat and the learning curve, share a reset seed."""
    tasks = range(40)
    runs = [protocol_seeds(0, tasks, 0, repeat=r) for r in range(4)]
    assert runs[0] == protocol_seeds(0, tasks)
    curve = protocol_seeds(0, tasks, snapshot_step=100)
    resets = [s for run in runs for s in run.final + run.trial] + curve.final + curve.trial
    assert len(set(resets)) == len(resets)
    assert len({run.actions for run in runs}) == len(runs)
    assert len({s for run in runs for s in run.expert_style}) == 4 * len(tasks)
