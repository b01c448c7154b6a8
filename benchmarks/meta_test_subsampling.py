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
import json
from pathlib import Path

import numpy as np
import torch

import policies.contextual.context as context
from benchmarks.trial_signal import inputs_of, per_seed
from pipeline.meta_test import run_meta_test
from pipeline.seeds import stream_rng
from pipeline.stages.meta_test_rollouts import _setting, _uses_images
from pipeline.statistics import REPLICATES, paired_difference
from policies.blocks.subsample import evenly_spaced

METHODS = ["mil", "wtl_trial", "wtl"]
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
    torch.set_num_threads(threads)  # the episodes follow the thread count's sums
    inputs, params = inputs_of(rollouts)
    methods = [m for m in METHODS if m in inputs]
    setting = _setting(params, inputs, _uses_images(inputs, methods))
    out: dict[str, dict[str, list]] = {name: {} for name in subsamplers}
    try:
        for policies, seeds in per_seed(inputs, params, setting.demos.task_ids, methods):
            for name, subsample in subsamplers.items():
                context.subsample_batch = subsample
                run = run_meta_test(
                    setting.suite, setting.envs, setting.demos, policies, seeds, False
                )
                for m in methods:
                    out[name].setdefault(m, []).append(run.successes(m).astype(float))
    finally:
        context.subsample_batch = ORIGINAL
        setting.envs.close()
    return {name: {m: np.stack(v, axis=1) for m, v in rows.items()} for name, rows in out.items()}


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
    rng = stream_rng("bootstrap", 0)
    report: dict = {"rollouts": str(args.rollouts), "methods": {}}
    print(f"{args.rollouts}: success with the original test-time steps, and each other choice")
    for m, b in grids["original"].items():
        report["methods"][m] = {"original": float(b.mean())}
        for name in ("spread", "interior"):
            a = grids[name][m]
            diff = paired_difference(a, b, REPLICATES, rng)
            lo, hi = diff["ci95"]
            report["methods"][m] |= {name: float(a.mean()), f"{name}-original": diff}
            print(
                f"  {m:<10} original {b.mean():.3f}, {name} {a.mean():.3f}: paired "
                f"{diff['mean']:+.3f} [{lo:+.3f}, {hi:+.3f}] ({a.shape[0]} tasks x "
                f"{a.shape[1]} seeds)"
            )
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
