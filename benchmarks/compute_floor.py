"""The least wall time a suite's default training can take on this machine (issue 21).

Every training stage upstream of a target (BC, MIL, MAML MIL, pi_I, pi_II), as the preset
configures it, takes its steps on a synthetic bank of the suite's shapes (bench_compile's
step: sample, forward, backward, clip, Adam) at one torch thread, alone; its CPU time is
``steps x seeds / rate``. Summed over the stages and divided by the cores, that is a lower
bound on the pipeline's wall time from its training alone, however the stages are
scheduled (demos, trials, rollouts and the writer come on top). Beside it: how fast one core
multiplies large matrices here, and how much of a step is in dense kernels (matrix products
and the temporal convolutions), which says how much a step could gain without computing
something else.

    uv run python benchmarks/compute_floor.py --target reacher_eval --bar-min 7
    uv run python benchmarks/compute_floor.py --target gripper_eval --bar-min 30
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import torch
from bench_compile import step_fn
from torch.profiler import ProfilerActivity, profile

from pipeline.config import load_config
from pipeline.suites import get_suite

ROOT = Path(__file__).resolve().parents[1]
TRAINING_STAGES = {"train_policy", "train_retrial"}
# dense kernels: matrix products, and the temporal convolutions (a matrix product per window)
DENSE_OPS = {
    "aten::mm",
    "aten::addmm",
    "aten::bmm",
    "aten::baddbmm",
    "aten::mkldnn_convolution",
    "aten::convolution_backward",
}


def gemm_gflops(size: int = 1024, repeats: int = 20) -> float:
    """One core's float32 matrix multiply rate on a large square product."""
    a, b = torch.randn(size, size), torch.randn(size, size)
    a @ b
    started = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * size**3 * repeats / (time.perf_counter() - started) / 1e9


def dense_share(step, steps: int = 10) -> float:
    """The fraction of a step's CPU time in dense kernels (matrix products, convolutions)."""
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        for _ in range(steps):
            step()
    events = prof.key_averages()
    total = sum(e.self_cpu_time_total for e in events)
    return sum(e.self_cpu_time_total for e in events if e.key in DENSE_OPS) / total


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--target", default="reacher_eval")
    parser.add_argument("--preset", default="default")
    parser.add_argument("--steps", type=int, default=60, help="timed steps per stage")
    parser.add_argument("--cores", type=int, default=os.cpu_count())
    parser.add_argument("--bar-min", type=float, help="the wall-time bar to compare, minutes")
    args = parser.parse_args()
    torch.set_num_threads(1)
    config = load_config(ROOT / "stages.yaml", args.preset)
    stages = [
        config.stages[name]
        for name in config.upstream_closure([args.target])
        if config.stages[name].fn in TRAINING_STAGES
    ]
    suite = get_suite(args.target.split("_")[0])  # reacher_eval -> the reacher suite
    features = suite.features({})
    state_dim = features["observation.state"]["shape"][0]
    action_dim = features["action"]["shape"][0]
    print(
        f"{args.target} ({args.preset}): {suite.name}, state {state_dim}, action {action_dim}, "
        f"one torch thread, {args.steps} steps per stage; large-GEMM rate "
        f"{gemm_gflops():.1f} GFLOP/s per core"
    )
    total = 0.0
    for spec in stages:
        step = step_fn(spec.name, state_dim, action_dim, "eager", suite.max_steps, args.preset)
        for _ in range(5):
            step()
        started = time.perf_counter()
        for _ in range(args.steps):
            step()
        rate = args.steps / (time.perf_counter() - started)
        seeds = len(spec.params["seeds"])
        cpu_s = spec.params["steps"] * seeds / rate
        total += cpu_s
        print(
            f"  {spec.name:<20} {rate:7.1f} steps/s x {spec.params['steps']:>6} steps x "
            f"{seeds} seeds = {cpu_s:7.0f} CPU-s   dense kernels {dense_share(step):.0%} of it"
        )
    floor = total / args.cores
    line = f"training: {total:.0f} CPU-s; on {args.cores} cores at least {floor / 60:.1f} min"
    if args.bar_min:
        line += f" (the bar: {args.bar_min:g} min, {floor / 60 / args.bar_min:.2f}x of it)"
    print(line)


if __name__ == "__main__":
    main()
