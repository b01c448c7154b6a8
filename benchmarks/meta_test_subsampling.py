"""Does the test-time subsampling of a short episode matter? Algorithm 2 again with other
deterministic choices of the context steps, the same checkpoints.

Training draws Algorithm 3's steps at random: the first and the last, the other U - 2
uniformly from the interior, so in expectation every interior step of a short episode is
shown equally often and the ends once. At test time the policies use the original code's
deterministic choice, ``sort(arange(U) mod T)`` for T <= U (``policies/blocks/subsample.py``):
for a 27-step episode the first 13 steps appear twice and the rest once, as if the first half
had been slowed down. Successful gripper trials (and demos) end early, so they are the ones
shown this way. This re-runs a rollouts stage's Algorithm 2 per training seed as the stage
did (its demos, reset seeds, final checkpoints; the rates equal the stage's), then once with
``spread`` steps for every length, ``rint(linspace(0, T - 1, U))`` (what the code already
uses for T > U), and once with ``interior``, Algorithm 3's expectation (the ends once, U - 2
evenly over the interior), and prints each against the original with the paired difference
per method on the same tasks and seeds. Only acting changes: nothing is retrained.

    uv run python benchmarks/meta_test_subsampling.py OUT/gripper_rollouts__base/<version>
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import policies.contextual.context as context
from benchmarks.acting_variants import report_differences, successes_under
from policies.blocks.subsample import evenly_spaced

ORIGINAL = context.subsample_batch


def spread_everywhere(lengths: np.ndarray, size: int, rng=None) -> np.ndarray:
    """Training's draw where ``rng`` is given; at test time U evenly spaced steps from the
    first to the last for every length (each step of a short episode ~U / T times)."""
    if rng is not None:
        return ORIGINAL(lengths, size, rng)
    return evenly_spaced(lengths, size)


def interior_spread(lengths: np.ndarray, size: int, rng=None) -> np.ndarray:
    """Training's draw where ``rng`` is given; at test time Algorithm 3's expectation: the
    first and the last step once each, the other U - 2 evenly spaced over the interior steps
    (so a short episode's ends are not shown ~U / T times, as the original choice shows
    them, and its last step's reward appears once, as in training)."""
    if rng is not None:
        return ORIGINAL(lengths, size, rng)
    lengths = np.asarray(lengths)
    interior = 1 + np.linspace(0.0, 1.0, size - 2)[None, :] * (lengths[:, None] - 3)
    out = np.concatenate(
        [np.zeros((len(lengths), 1)), np.rint(interior), (lengths - 1)[:, None]], axis=1
    ).astype(np.int64)
    # no interior (T <= 2): every step, evenly, as ``spread_everywhere``
    return np.where(lengths[:, None] > 2, out, spread_everywhere(lengths, size))


def successes(
    rollouts: Path, subsamplers: dict[str, object], threads: int = 1
) -> dict[str, dict[str, np.ndarray]]:
    """{subsampler name: {method: success (tasks, seeds)}}: the rollouts stage's Algorithm 2
    per training seed with each test-time subsampler in turn."""
    patches = {name: (lambda f=f: subsampling(f)) for name, f in subsamplers.items()}
    return successes_under(rollouts, patches, threads)


@contextmanager
def subsampling(subsample) -> Iterator[None]:
    """The policies' context steps chosen by ``subsample`` while it runs."""
    context.subsample_batch = subsample
    try:
        yield
    finally:
        context.subsample_batch = ORIGINAL


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("rollouts", type=Path, help="a gripper rollouts stage's output dir")
    parser.add_argument("--threads", type=int, default=1, help="the stage's torch threads")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()
    grids = successes(
        args.rollouts,
        {"original": ORIGINAL, "spread": spread_everywhere, "interior": interior_spread},
        args.threads,
    )
    print(f"{args.rollouts}: success with the original test-time steps, and each other choice")
    report_differences(grids, "original", args.rollouts, args.json)


if __name__ == "__main__":
    main()
