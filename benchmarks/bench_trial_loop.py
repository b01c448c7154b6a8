"""The trial loop's frames/s: pi_I (one seed of a trial-policy stage) acting in the camera
env through the keypoint encoder, 32 sub-envs, as ``collect_trials`` runs it; the envs made
once, one warm-up batch, then ``--tasks`` meta-train tasks timed (``collect_trials``'s
``trials_in``, first trial of each task at the stage's seed 0). Prints the episodes'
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
from pipeline.stages.collect_trials import trials_in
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
    tasks = [t for t in demos.tasks if t.split == "meta_train"][: args.envs + args.tasks]
    jobs = [(args.seed, t, 0, int(t.episodes[0])) for t in tasks]  # as collect_trials's
    envs = dataset_envs(args.demos, demos.header, args.envs, False)

    def trials(lo: int, hi: int):
        return trials_in(envs, policy, demos, jobs[lo:hi], 0, args.seed)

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
