"""Env step throughput against a raw mujoco.mj_step loop on the same model and substeps.

Blocks of the three loops are interleaved and the median block rate is reported, so machine
noise hits all three alike. Run: uv run python benchmarks/bench_env_step.py
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import mujoco
import numpy as np

import env  # noqa: F401
from env.reacher import ReacherEnv


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=5000, help="steps per block")
    parser.add_argument("--blocks", type=int, default=15)
    args = parser.parse_args()
    actions = np.random.default_rng(0).uniform(-1, 1, (args.steps, 2))

    bare = ReacherEnv()
    bare.reset(seed=0)
    made = gym.make("wtl/Reacher-v0", disable_env_checker=True)
    made.reset(seed=0)
    model, data, substeps = bare.model, bare.data, bare.frame_skip

    def env_block(e):
        started = time.perf_counter()
        for a in actions:
            e.step(a)
        return args.steps / (time.perf_counter() - started)

    def made_block():
        started = time.perf_counter()
        for a in actions:
            *_, truncated, _ = made.step(a)
            if truncated:
                made.reset()
        return args.steps / (time.perf_counter() - started)

    def raw_block():
        started = time.perf_counter()
        for a in actions:
            data.ctrl[:] = a
            mujoco.mj_step(model, data, nstep=substeps)
        return args.steps / (time.perf_counter() - started)

    rates = {"raw": [], "env": [], "made": []}
    for _ in range(args.blocks):
        rates["raw"].append(raw_block())
        rates["env"].append(env_block(bare))
        rates["made"].append(made_block())
    raw, bare_rate, made_rate = (statistics.median(rates[k]) for k in ("raw", "env", "made"))
    print(f"raw mj_step loop (nstep={substeps}) : {raw:9.0f} steps/s")
    share = {"env": bare_rate / raw, "made": made_rate / raw}
    print(
        f"ReacherEnv.step                  : {bare_rate:9.0f} steps/s  ({share['env']:.0%} of raw)"
    )
    print(
        f"gym.make(...).step (TimeLimit)   : {made_rate:9.0f} steps/s  ({share['made']:.0%} of raw)"
    )


if __name__ == "__main__":
    main()
