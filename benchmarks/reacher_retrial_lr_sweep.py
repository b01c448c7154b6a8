"""Choose pi_II's learning rate on the meta-validation tasks (never on meta-test).

Trains pi_II on the default pipeline's demos and trials for each learning rate (cosine decay,
the preset's steps and batch) and reports the closed-loop WTL return on the meta_val tasks,
with the trial made by the pipeline's own pi_I. Needs `uv run wtl run reacher_trials` first.

Run: uv run python benchmarks/reacher_retrial_lr_sweep.py --lrs 2e-3 4e-3 6e-3 1e-2
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch

from pipeline.config import load_config
from pipeline.episode_bank import load_episode_bank
from pipeline.meta_batches import RetrialSampler
from pipeline.meta_test import run_meta_test
from pipeline.rollout import make_vector_env
from pipeline.runner import output_path
from pipeline.stages.evaluate import meta_test_demos
from pipeline.suites import get_suite
from policies.contextual.context import to_tensors
from policies.factory import load_policy, make_policy


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--lrs", type=float, nargs="+", default=[2e-3, 4e-3, 6e-3, 1e-2])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--preset", default="default")
    parser.add_argument("--out", default="outputs")
    args = parser.parse_args()
    config = load_config("stages.yaml", args.preset)
    params = config.stages["reacher_wtl"].params
    demos_root = output_path(config, args.out, "reacher_demos")
    demos = load_episode_bank(demos_root, ("task_id",))
    trials = load_episode_bank(
        output_path(config, args.out, "reacher_trials"),
        ("task_id", "cond_episode_index", "policy_seed"),
    )
    stats = json.loads((demos_root / "meta" / "stats.json").read_text())
    trial_policy = load_policy(
        output_path(config, args.out, "reacher_wtl_trial") / f"seed_{args.seed}", "wtl_trial"
    )
    suite = get_suite("wtl/Reacher-v0")
    val = meta_test_demos(demos, "meta_val", 0)
    envs = make_vector_env(suite.env_id, len(val))
    for lr in args.lrs:
        torch.manual_seed(args.seed)
        policy = make_policy("wtl", 12, 2, stats)
        sampler = RetrialSampler(demos, trials, policy.config, args.seed)
        rng = np.random.default_rng(args.seed)
        optimizer = torch.optim.Adam(policy.parameters(), lr=lr)
        schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, params["steps"])
        for _ in range(params["steps"]):
            raw = sampler.sample(params["batch_tasks"], rng)
            loss, _ = policy(to_tensors(raw, "cpu"))
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
            optimizer.step()
            schedule.step()
        policy.eval()
        result = run_meta_test(
            suite,
            envs,
            val,
            {"wtl_trial": trial_policy, "wtl": policy},
            args.seed,
            include_expert=False,
        )
        print(
            f"lr {lr:g}: meta_val WTL return {result.returns('wtl').mean():.3f} "
            f"({len(val)} tasks, {params['steps']} steps, seed {args.seed})",
            flush=True,
        )


if __name__ == "__main__":
    main()
