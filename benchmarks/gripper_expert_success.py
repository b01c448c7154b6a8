"""Scripted demonstrator success per task type, in the original and the swapped layouts.

Tasks come from ``task_suite(seed)`` for several seeds (each seed: 96 tasks per type, new
demo targets, edges and layouts), so the default measures 192 tasks per type and layout.
Failures are broken down by the env's failure-analysis outcome.

Run: uv run python benchmarks/gripper_expert_success.py [--suites 2]
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

import numpy as np

from env.gripper.expert import GripperExpert
from env.gripper.outcomes import classify
from env.gripper.tasks import ARRANGEMENTS, FAMILIES, TASK_TYPES, task_suite
from pipeline.rollout import make_vector_env, rollout_in_batches
from pipeline.seeds import stream_seed


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--suites", type=int, default=2, help="task_suite seeds to draw from")
    parser.add_argument("--batch-envs", type=int, default=32)
    parser.add_argument("--families", nargs="*", default=list(FAMILIES), choices=FAMILIES)
    args = parser.parse_args()
    tasks = [t for seed in range(args.suites) for _, t in task_suite(seed)]
    tasks = [t for t in tasks if t.family in args.families]
    jobs = [t.in_arrangement(a) for t in tasks for a in ARRANGEMENTS]
    envs = make_vector_env("wtl/Gripper-v0", args.batch_envs)
    expert = GripperExpert(0)
    started = time.perf_counter()
    episodes = rollout_in_batches(
        envs,
        lambda index: expert.batch_policy([jobs[i] for i in index]),
        jobs,
        [stream_seed("demo", 7, i, 0, 0) for i in range(len(jobs))],
        50,
        info_keys=("episode_facts",),
    )
    elapsed = time.perf_counter() - started
    rows: dict[tuple, list[bool]] = {}
    failures: dict[tuple, Counter] = {}
    for task, episode in zip(jobs, episodes, strict=True):
        key = (task.family, task.task_type, task.arrangement)
        rows.setdefault(key, []).append(episode.success)
        if not episode.success:
            outcome = classify(task.family, task.target(), episode.infos["episode_facts"][-1])
            failures.setdefault(key, Counter())[outcome] += 1
    print(f"{len(jobs)} episodes in {elapsed:.0f} s ({len(jobs) / elapsed:.1f} episodes/s)\n")
    print("| type | tasks | original | swapped | failures (outcome) |")
    print("| ---- | ----: | -------: | ------: | ------------------ |")
    for family in args.families:
        for task_type in TASK_TYPES:
            cells = [np.mean(rows[(family, task_type, a)]) for a in ARRANGEMENTS]
            n = len(rows[(family, task_type, "original")])
            broken = sum(
                (failures.get((family, task_type, a), Counter()) for a in ARRANGEMENTS), Counter()
            )
            notes = ", ".join(f"{k} {v}" for k, v in sorted(broken.items())) or "-"
            print(f"| {family} {task_type} | {n} | {cells[0]:.1%} | {cells[1]:.1%} | {notes} |")
    overall = np.mean([e.success for e in episodes])
    print(f"\noverall: {overall:.2%} of {len(jobs)} episodes")


if __name__ == "__main__":
    main()
