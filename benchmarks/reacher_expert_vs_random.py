"""Mean return of the scripted reacher expert and of a uniform random policy, same tasks.

Run: uv run python benchmarks/reacher_expert_vs_random.py [--tasks 1000]
"""

from __future__ import annotations

import argparse

import numpy as np

from env.reacher import MAX_EPISODE_STEPS, ReacherTask
from env.reacher_expert import ReacherExpert
from pipeline.rollout import make_vector_env, rollout
from pipeline.seeds import stream_seed


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--tasks", type=int, default=1000)
    parser.add_argument("--batch", type=int, default=100)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    tasks = [ReacherTask.sample(rng) for _ in range(args.tasks)]
    envs = make_vector_env("wtl/Reacher-v0", args.batch)
    expert, noise = ReacherExpert(), np.random.default_rng(1)
    results = {"expert": [], "random": []}
    for start in range(0, args.tasks, args.batch):
        batch = tasks[start : start + args.batch]
        seeds = [stream_seed("demo", 0, start + i, 0, 0) for i in range(len(batch))]
        policies = {
            "expert": expert.batch_policy(batch),
            "random": lambda o, _t: noise.uniform(-1, 1, (len(o), 2)),
        }
        for name, act in policies.items():
            results[name] += rollout(envs, act, batch, seeds, MAX_EPISODE_STEPS)
    for name, episodes in results.items():
        returns = np.array([e.ret for e in episodes])
        success = np.mean([e.successes[-1] for e in episodes])
        half = 1.96 * returns.std(ddof=1) / np.sqrt(len(returns))
        print(
            f"{name:<7} mean return {returns.mean():7.2f} +- {half:.2f} (95% CI), "
            f"final-step success {success:.3f}, {len(returns)} tasks"
        )


if __name__ == "__main__":
    main()
