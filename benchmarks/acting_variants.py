"""Acting differently, the same checkpoints: Algorithm 2 again as a rollouts stage ran it,
then under each test-time variant of how the MDN policies act, with the paired difference per
method on the same tasks, seeds and layouts. Nothing is retrained, so a variant here costs a
rollouts stage's time (a minute or two on meta_val), not a training run's.

- ``sticky R``: keep the mixture component chosen at the previous step while its weight is at
  least 1/R of the most probable one's (R = 1 is the default, the most probable component
  every step). Asks whether the deterministic action hops between components (modes) in
  the closed loop, as a multimodal policy's can.
- ``averaged N``: each policy's context (demo, and trial for pi_II) embedded from N of
  training's random Algorithm 3 draws of the context steps and averaged, in place of the one
  deterministic test-time choice (test-time augmentation of the context).

Run it on meta_val rollouts (meta-test never chooses anything):

    uv run python benchmarks/acting_variants.py OUT/gripper_rollouts__base/<version> \\
        --sticky 2 4 8 --averaged 16
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

import pipeline.meta_test as meta_test
from benchmarks.trial_signal import inputs_of, per_seed
from pipeline.seeds import stream_rng
from pipeline.stages.meta_test_rollouts import _setting, _uses_images
from pipeline.statistics import REPLICATES, paired_difference
from policies.blocks.heads import MDNHead
from policies.contextual.context import demo_context, to_tensors, trial_context

METHODS = ["mil", "wtl_trial", "wtl"]
Patch = Callable[[], AbstractContextManager]  # a variant: what to change while it runs


def successes_under(
    rollouts: Path, variants: dict[str, Patch], threads: int = 1
) -> dict[str, dict[str, np.ndarray]]:
    """{variant: {method: success (tasks, seeds x runs)}}: the rollouts stage's Algorithm 2 per
    training seed and run, once under each variant's patch."""
    torch.set_num_threads(threads)  # the episodes follow the thread count's sums
    inputs, params = inputs_of(rollouts)
    methods = [m for m in METHODS if m in inputs]
    setting = _setting(params, inputs, _uses_images(inputs, methods))
    out: dict[str, dict[str, list]] = {name: {} for name in variants}
    try:
        for policies, seeds in per_seed(inputs, params, setting.demos.task_ids, methods):
            for name, patch in variants.items():
                with patch():
                    run = meta_test.run_meta_test(
                        setting.suite, setting.envs, setting.demos, policies, seeds, False
                    )
                for m in methods:
                    out[name].setdefault(m, []).append(run.successes(m).astype(float))
    finally:
        setting.envs.close()
    return {name: {m: np.stack(v, axis=1) for m, v in rows.items()} for name, rows in out.items()}


@contextmanager
def sticky_components(ratio: float) -> Iterator[None]:
    """Deterministic MDN actions keep the previous step's component while its weight is at
    least 1/``ratio`` of the largest; each batch of episodes starts from the most probable."""
    previous: dict[str, torch.Tensor | None] = {"index": None}
    head_act, make_act = MDNHead.act, meta_test.policy_act_fn

    def act(self: MDNHead, features: torch.Tensor, sample: bool = False) -> torch.Tensor:
        if sample:  # pi_I's sampled trials are left as they are
            return head_act(self, features, sample)
        logits, means, _ = self.mixture(features)
        log_w = F.log_softmax(logits, -1)
        index = log_w.argmax(-1)
        if previous["index"] is not None:
            kept = log_w.gather(-1, previous["index"][:, None])[:, 0]
            index = torch.where(
                kept >= log_w.max(-1).values - math.log(ratio), previous["index"], index
            )
        previous["index"] = index
        pick = index[:, None, None].expand(-1, 1, self.action_dim)
        return means.gather(-2, pick).squeeze(-2)

    def policy_act_fn(*args, **kwargs):
        inner, state = make_act(*args, **kwargs), {"index": None}

        def batch_act(obs, step: int) -> np.ndarray:
            previous["index"] = state["index"]  # this batch's own previous choice
            actions = inner(obs, step)
            state["index"] = previous["index"]
            return actions

        return batch_act

    MDNHead.act, meta_test.policy_act_fn = act, policy_act_fn
    try:
        yield
    finally:
        MDNHead.act, meta_test.policy_act_fn = head_act, make_act


@contextmanager
def averaged_context(draws: int) -> Iterator[None]:
    """Each batch's context embedded from ``draws`` random Algorithm 3 draws and averaged
    (state-space policies; the draws seeded by the batch's first episode, so every method and
    seed sees the same steps)."""
    make_act = meta_test.policy_act_fn

    def policy_act_fn(policy, demos, index, trials=None, sample=None, policy_view=None):
        config = policy.config
        if not (config.uses_demo or config.uses_trial) or config.uses_images:
            return make_act(policy, demos, index, trials, sample, policy_view)
        rng, embed = np.random.default_rng(int(index[0])), policy.embed_context

        def averaged(_deterministic: dict) -> torch.Tensor:
            """In place of the one test-time choice of steps ``make_act`` embeds."""
            contexts = []
            for _ in range(draws):
                inputs = demo_context(config, demos.subset(index), rng)
                if trials is not None:
                    inputs.update(trial_context(config, trials.subset(index), rng))
                contexts.append(embed(to_tensors(inputs, next(policy.parameters()).device)))
            return torch.stack(contexts).mean(0)

        policy.embed_context = averaged  # only while make_act embeds this batch's context
        try:
            return make_act(policy, demos, index, trials, sample, policy_view)
        finally:
            del policy.embed_context

    meta_test.policy_act_fn = policy_act_fn
    try:
        yield
    finally:
        meta_test.policy_act_fn = make_act


def report_differences(
    grids: dict[str, dict[str, np.ndarray]], reference: str, rollouts: Path, path: Path | None
) -> dict:
    """Each variant's success per method against ``reference``'s, with the paired difference
    on the same tasks and seed runs: printed, and written to ``path`` as JSON if given."""
    rng = stream_rng("bootstrap", 0)
    report: dict = {"rollouts": str(rollouts), "methods": {}}
    for m, b in grids[reference].items():
        report["methods"][m] = {reference: float(b.mean())}
        for name in [v for v in grids if v != reference]:
            a = grids[name][m]
            diff = paired_difference(a, b, REPLICATES, rng)
            lo, hi = diff["ci95"]
            report["methods"][m] |= {name: float(a.mean()), f"{name}-{reference}": diff}
            print(
                f"  {m:<10} {reference} {b.mean():.3f}, {name} {a.mean():.3f}: paired "
                f"{diff['mean']:+.3f} [{lo:+.3f}, {hi:+.3f}] ({a.shape[0]} tasks x "
                f"{a.shape[1]} seed runs)"
            )
    if path:
        path.write_text(json.dumps(report, indent=1))
    return report


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("rollouts", type=Path, help="a gripper rollouts stage's output dir")
    parser.add_argument("--sticky", type=float, nargs="*", default=[], help="ratios R > 1")
    parser.add_argument("--averaged", type=int, nargs="*", default=[], help="draws N")
    parser.add_argument("--threads", type=int, default=1, help="the stage's torch threads")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args()
    variants: dict[str, Patch] = {"original": nullcontext}
    variants |= {f"sticky {r:g}": lambda r=r: sticky_components(r) for r in args.sticky}
    variants |= {f"averaged {n}": lambda n=n: averaged_context(n) for n in args.averaged}
    grids = successes_under(args.rollouts, variants, args.threads)
    print(f"{args.rollouts}: success as the stage acted (original), and under each variant")
    report_differences(grids, "original", args.rollouts, args.json)


if __name__ == "__main__":
    main()
