"""The trial loop's frames/s: pi_I (one seed of a trial-policy stage) acting in the camera
env through the keypoint encoder, 32 sub-envs, as ``collect_trials`` runs it; the envs made
once, one warm-up batch, then ``--tasks`` meta-train tasks timed. Prints the episodes'
frames and successes too, so two code versions can be compared episode for episode.

Run alone: ``uv run python benchmarks/bench_trial_loop.py DIR/gripper_keypoint_demos/<v>
DIR/gripper_wtl_trial/<v>``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch

from pipeline.checkpoints import seed_paths
from pipeline.episode_bank import load_episode_bank
from pipeline.keypoint_encoder import dataset_envs
from pipeline.meta_test import demos_of, policy_act_fn
from pipeline.rollout import rollout_in_batches
from pipeline.suites import get_suite
from policies.factory import load_policy


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("demos", type=Path, help="a keypoint demos dataset")
    parser.add_argument("trial_policy", type=Path, help="a trial-policy stage's output")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tasks", type=int, default=64)
    parser.add_argument("--envs", type=int, default=32)
    args = parser.parse_args()
    torch.set_num_threads(1)
    policy = load_policy(seed_paths(args.trial_policy)[args.seed], "wtl_trial")
    demos = load_episode_bank(args.demos, extra=("task_id",))
    suite = get_suite(demos.header["env_id"])
    tasks = [t for t in demos.tasks if t.split == "meta_train"][: args.envs + args.tasks]
    envs = dataset_envs(args.demos, demos.header, args.envs, False)
    torch.manual_seed(0)

    def trials(lo: int, hi: int):
        mine = demos_of(demos, tasks[lo:hi], [int(t.episodes[0]) for t in tasks[lo:hi]])
        return rollout_in_batches(
            envs,
            lambda b: policy_act_fn(
                policy, mine.episodes, b, sample=True, policy_view=suite.policy_view
            ),
            [suite.task_from_facts(f) for f in mine.facts],
            list(range(lo, hi)),
            suite.max_steps,
            info_keys=suite.info_keys,
        )

    trials(0, args.envs)  # warm-up
    started = time.perf_counter()
    episodes = trials(args.envs, len(tasks))
    seconds = time.perf_counter() - started
    frames = sum(e.length for e in episodes)
    print(
        f"{len(episodes)} trials, {frames} frames in {seconds:.1f} s: {frames / seconds:.1f} "
        f"frames/s; {sum(e.success for e in episodes)} successes"
    )


if __name__ == "__main__":
    main()
