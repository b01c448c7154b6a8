"""Gradient steps/s of each reacher policy at the paper's batch (100 tasks x 40 steps).

Batches have the real shapes (12-D state, 2-D action, 50-step trials); the time is the
forward + backward + Adam step, plus the batch sampling the training stage does, measured on
a synthetic episode bank. Run: uv run python benchmarks/bench_train_step.py [--device cuda]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from pipeline.episode_bank import EpisodeBank
from pipeline.meta_batches import ImitationSampler, RetrialSampler
from pipeline.methods import method
from pipeline.tasks import TaskRecord
from policies.contextual.context import to_tensors
from policies.factory import make_policy


def synthetic_banks(
    n_tasks: int = 2000, horizon: int = 50, state_dim: int = 12, action_dim: int = 2
):
    """Demos (2 per task) and trials (1 per task) of random numbers with a suite's shapes."""
    rng = np.random.default_rng(0)
    n = 2 * n_tasks

    def bank(episodes, columns, tasks):
        return EpisodeBank(
            states=rng.standard_normal((episodes, horizon, state_dim)).astype(np.float32),
            actions=rng.uniform(-1, 1, (episodes, horizon, action_dim)).astype(np.float32),
            rewards=-rng.random((episodes, horizon)).astype(np.float32),
            lengths=np.full(episodes, horizon),
            success=np.zeros(episodes, bool),
            step_success=np.zeros((episodes, horizon), bool),
            columns=columns,
            tasks=tasks,
            header={},
        )

    tasks = [TaskRecord(i, "meta_train", {}, "", [2 * i, 2 * i + 1]) for i in range(n_tasks)]
    demos = bank(n, {"task_id": np.repeat(np.arange(n_tasks), 2)}, tasks)
    trials = bank(
        n_tasks,
        {
            "task_id": np.arange(n_tasks),
            "policy_seed": np.zeros(n_tasks),
            "cond_episode_index": 2 * np.arange(n_tasks),
        },
        tasks,
    )
    return demos, trials


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--batch-tasks", type=int, default=100)
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    args = parser.parse_args()
    demos, trials = synthetic_banks()
    print(
        f"device {args.device}, torch threads {torch.get_num_threads()}, "
        f"batch {args.batch_tasks} tasks x 40 steps"
    )
    for name in ("bc", "mil", "wtl_trial", "wtl"):
        policy = make_policy(method(name).policy_type, 12, 2, device=args.device)
        sampler = (
            RetrialSampler(demos, trials, policy.config, 0)
            if name == "wtl"
            else ImitationSampler(demos, policy.config)
        )
        optimizer = torch.optim.Adam(policy.parameters(), lr=1e-3)
        rng = np.random.default_rng(0)

        def step(policy=policy, sampler=sampler, optimizer=optimizer, rng=rng):
            raw = sampler.sample(args.batch_tasks, rng)
            batch = to_tensors(raw, args.device)
            loss, _ = policy(batch)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()

        for _ in range(10):
            step()
        if args.device.startswith("cuda"):
            torch.cuda.synchronize()
        started = time.perf_counter()
        for _ in range(args.steps):
            step()
        if args.device.startswith("cuda"):
            torch.cuda.synchronize()
        rate = args.steps / (time.perf_counter() - started)
        print(f"{name:<10} {rate:8.1f} gradient steps/s")


if __name__ == "__main__":
    main()
