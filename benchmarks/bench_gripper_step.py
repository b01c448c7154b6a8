"""Gripper env step throughput against a raw mujoco.mj_step loop, and rendering frames/s.

Both loops run the same expert episodes on the same model: the env through ``step`` (action
handling, contact reads every 4 physics steps, success and failure-analysis facts, the
observation), the raw loop by setting the mocap target and finger control and calling
``mj_step(nstep=20)``, the env's substeps. Rounds of the loops are interleaved and the median
round is reported, so machine noise hits both alike. Then the scene camera renders at
300x220 (EGL; Mesa on a CPU here).

Run: uv run python benchmarks/bench_gripper_step.py
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import mujoco
import numpy as np

from env.gripper.env import FINGER_RANGE, FRAME_SKIP, GripperEnv
from env.gripper.expert import GripperExpert, Style
from env.gripper.tasks import task_suite


def record(gripper: GripperEnv, tasks, seeds) -> list[np.ndarray]:
    """The expert's action sequences (one per task), for both loops to replay."""
    expert, runs = GripperExpert(0), []
    for task, seed in zip(tasks, seeds, strict=True):
        obs, _ = gripper.reset(seed=seed, options={"task": task})
        style, actions = Style.sample(np.random.default_rng(seed)), []
        for _ in range(50):
            actions.append(expert.act(obs, task, style))
            obs, _, terminated, _, _ = gripper.step(actions[-1])
            if terminated:
                break
        runs.append(np.array(actions))
    return runs


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=48)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--frames", type=int, default=300, help="frames to render")
    args = parser.parse_args()
    suite = [t for _, t in task_suite()]
    tasks = suite[: args.episodes]  # six object sets, every family and type
    seeds = list(range(len(tasks)))
    gripper = GripperEnv()
    runs = record(gripper, tasks, seeds)

    def env_round() -> float:
        spent, steps = 0.0, 0
        for task, seed, actions in zip(tasks, seeds, runs, strict=True):
            gripper.reset(seed=seed, options={"task": task})
            started = time.perf_counter()
            for a in actions:
                gripper.step(a)
            spent += time.perf_counter() - started
            steps += len(actions)
        return steps / spent

    def raw_round() -> float:
        spent, steps = 0.0, 0
        for task, seed, actions in zip(tasks, seeds, runs, strict=True):
            gripper.reset(seed=seed, options={"task": task})  # same start state, not timed
            model, data, mocap = gripper.model, gripper.data, gripper.ids.target_mocap
            started = time.perf_counter()
            for a in actions:
                data.mocap_pos[mocap] = a[:3]
                data.ctrl[0] = a[6] * FINGER_RANGE
                mujoco.mj_step(model, data, nstep=FRAME_SKIP)
            spent += time.perf_counter() - started
            steps += len(actions)
        return steps / spent

    rates = {"raw": [], "env": []}
    for _ in range(args.rounds):
        rates["raw"].append(raw_round())
        rates["env"].append(env_round())
    raw, stepped = statistics.median(rates["raw"]), statistics.median(rates["env"])
    steps = sum(map(len, runs))
    print(f"{len(tasks)} expert episodes ({steps} steps), {FRAME_SKIP} physics steps each")
    print(f"raw mj_step(nstep={FRAME_SKIP}) loop: {raw:,.0f} steps/s")
    print(f"GripperEnv.step:              {stepped:,.0f} steps/s ({stepped / raw:.0%} of raw)")

    camera = GripperEnv(obs_type="pixels_agent_pos")
    camera.reset(seed=0, options={"task": tasks[0]})
    camera.mujoco_renderer.render("rgb_array")  # context creation, not timed
    started = time.perf_counter()
    for _ in range(args.frames):
        camera.mujoco_renderer.render("rgb_array")
    fps = args.frames / (time.perf_counter() - started)
    print(f"render 300x220 rgb (MUJOCO_GL={os.environ['MUJOCO_GL']}): {fps:.1f} frames/s")


if __name__ == "__main__":
    main()
