"""`torch.compile` against eager for the default pipeline's training steps (issue 21).

The policies as stages.yaml's default preset configures them (gripper pi_II, MIL, pi_I;
reacher pi_II), at its batch, on synthetic banks of the suite's shapes; the step is the
training stage's (sample, forward, backward, clip, Adam). Three ways to run the forward:

- eager: as the training stage does today;
- compiled: ``torch.compile(policy)``; the forward ends in ``float(loss.detach())`` (the
  logged loss), a graph break;
- compiled, loss only: the same computation without the logged float, compiled whole.

Eager and compiled steps alternate in blocks so a neighbour's load falls on both; each rate
is the median over blocks. The compile time (the first steps) is reported apart: it is what a
stage pays once per seed. Run alone: ``uv run python benchmarks/bench_compile.py``
(``--threads`` sets torch's intra-op threads, default 1 as the stages run).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import torch
from bench_train_step import synthetic_banks

from pipeline.config import load_config
from pipeline.meta_batches import ImitationSampler, RetrialSampler
from pipeline.methods import method
from policies.contextual.configuration_contextual import ACTION_KEY, STATE_KEY
from policies.contextual.context import to_tensors
from policies.factory import make_policy

ROOT = Path(__file__).resolve().parents[1]
# (stage of the default preset, state dim, action dim): the suites' shapes
CASES = [
    ("gripper_wtl", 25, 7),
    ("gripper_mil", 25, 7),
    ("gripper_wtl_trial", 25, 7),
    ("reacher_wtl", 12, 2),
]


def loss_only(policy):
    """The policy's training loss without the logged float, so nothing breaks the graph."""

    def loss(batch):
        context = policy.embed_context(batch)
        features = policy._features(batch[STATE_KEY], context, None)
        target = policy._head_action(batch[ACTION_KEY], batch[STATE_KEY])
        return policy.head.loss(features, target).mean()

    return loss


def step_fn(
    stage: str,
    state_dim: int,
    action_dim: int,
    mode: str,
    horizon: int = 50,
    preset: str = "default",
):
    """One training step of ``stage`` as ``preset`` configures it, on synthetic episodes of
    ``horizon`` steps, its forward run as ``mode`` says."""
    params = load_config(ROOT / "stages.yaml", preset).stages[stage].params
    torch.manual_seed(0)
    policy = make_policy(
        method(params["policy"]).policy_type,
        state_dim,
        action_dim,
        optimizer_lr=params["lr"],
        **params["policy_config"],
    )
    demos, trials = synthetic_banks(500, horizon, state_dim, action_dim)
    target_steps = params["target_steps"] or None
    sampler = (
        RetrialSampler(demos, trials, policy.config, 0, target_steps=target_steps)
        if params["policy"] == "wtl"
        else ImitationSampler(demos, policy.config, target_steps=target_steps)
    )
    forward = {
        "eager": lambda b: policy(b)[0],
        "compiled": (lambda m: lambda b: m(b)[0])(torch.compile(policy)),
        "compiled, loss only": torch.compile(loss_only(policy)),
    }[mode]
    optimizer = torch.optim.Adam(policy.parameters(), lr=params["lr"])
    rng = np.random.default_rng(0)
    batch_tasks = params["batch_tasks"]

    def step() -> None:
        batch = to_tensors(sampler.sample(batch_tasks, rng), "cpu")
        loss = forward(batch)
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
        optimizer.step()

    return step


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--steps", type=int, default=50, help="steps per block")
    parser.add_argument("--blocks", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(
        f"torch {torch.__version__}, {args.threads} thread(s), {args.blocks} blocks of "
        f"{args.steps} steps, medians"
    )
    modes = ("eager", "compiled", "compiled, loss only")
    for stage, state_dim, action_dim in CASES:
        steps, warm = {}, {}
        for mode in modes:
            steps[mode] = step_fn(stage, state_dim, action_dim, mode)
            started = time.perf_counter()
            for _ in range(3):  # compiles (and recompiles for the second shapes) here
                steps[mode]()
            warm[mode] = time.perf_counter() - started
        rates = {mode: [] for mode in modes}
        for _ in range(args.blocks):
            for mode in modes:
                started = time.perf_counter()
                for _ in range(args.steps):
                    steps[mode]()
                rates[mode].append(args.steps / (time.perf_counter() - started))
        eager = statistics.median(rates["eager"])
        line = ", ".join(
            f"{mode} {statistics.median(rates[mode]):.1f} steps/s "
            f"({statistics.median(rates[mode]) / eager:.2f}x; first 3 steps {warm[mode]:.1f} s)"
            for mode in modes
        )
        print(f"{stage:<18} {line}", flush=True)


if __name__ == "__main__":
    main()
