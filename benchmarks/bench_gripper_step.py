"""Gripper env step throughput against a raw mujoco.mj_step loop, and rendering frames/s.

Both loops simulate the same expert episodes on the same model: the env through ``step``
(action handling, contact reads every 4 physics steps, success and failure-analysis facts,
the observation), the raw loop by setting the mocap target and finger control the env set
for that action and calling ``mj_step(nstep=20)``, the env's substeps. The two run episode by
episode, back to back, and the median of several rounds is reported, so machine noise hits
both alike. Then the scene camera renders at 300x220 (EGL; Mesa on a CPU here).

Run: uv run python benchmarks/bench_gripper_step.py
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import mujoco
import numpy as np

from env.gripper.env import FRAME_SKIP, GripperEnv
from env.gripper.expert import GripperExpert, Style
from env.gripper.tasks import task_suite


def record(gripper: GripperEnv, tasks, seeds) -> list[tuple[np.ndarray, list]]:
    """Per task, the expert's actions and the mocap target and finger control the env set
    for each (so the raw loop simulates exactly the same motion)."""
    expert, runs = GripperExpert(0), []
    for task, seed in zip(tasks, seeds, strict=True):
        obs, _ = gripper.reset(seed=seed, options={"task": task})
        style, actions, controls = Style.sample(np.random.default_rng(seed)), [], []
        for _ in range(50):
            actions.append(expert.act(obs, task, style))
            obs, _, terminated, _, _ = gripper.step(actions[-1])
            mocap = gripper.ids.target_mocap
            controls.append(
                (
                    gripper.data.mocap_pos[mocap].copy(),
                    gripper.data.mocap_quat[mocap].copy(),
                    float(gripper.data.ctrl[0]),
                )
            )
            if terminated:
                break
        runs.append((np.array(actions), controls))
    return runs


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=48)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--frames", type=int, default=300, help="frames to render")
    args = parser.parse_args()
    suite = [t for _, t in task_suite()]
    tasks = suite[: args.episodes]  # six object sets, every family and type
    seeds = list(range(len(tasks)))
    gripper = GripperEnv()
    runs = record(gripper, tasks, seeds)

    def env_episode(task, seed, actions) -> float:
        gripper.reset(seed=seed, options={"task": task})
        started = time.perf_counter()
        for a in actions:
            gripper.step(a)
        return time.perf_counter() - started

    def raw_episode(task, seed, controls) -> float:
        gripper.reset(seed=seed, options={"task": task})  # same start state, not timed
        model, data, mocap = gripper.model, gripper.data, gripper.ids.target_mocap
        started = time.perf_counter()
        for position, quat, fingers in controls:
            data.mocap_pos[mocap] = position
            data.mocap_quat[mocap] = quat
            data.ctrl[0] = fingers
            mujoco.mj_step(model, data, nstep=FRAME_SKIP)
        return time.perf_counter() - started

    # episode by episode, raw and env back to back; one rate per round, the median round
    n_steps = sum(len(actions) for actions, _ in runs)
    rates = {"raw": [], "env": []}
    for _ in range(args.rounds):
        spent = {"raw": 0.0, "env": 0.0}
        for task, seed, (actions, controls) in zip(tasks, seeds, runs, strict=True):
            spent["raw"] += raw_episode(task, seed, controls)
            spent["env"] += env_episode(task, seed, actions)
        for key in rates:
            rates[key].append(n_steps / spent[key])
    raw, stepped = statistics.median(rates["raw"]), statistics.median(rates["env"])
    ratios = sorted(e / r for e, r in zip(rates["env"], rates["raw"], strict=True))
    print(f"{len(tasks)} expert episodes ({n_steps} steps), {FRAME_SKIP} physics steps each")
    print(f"raw mj_step(nstep={FRAME_SKIP}) loop: {raw:,.0f} steps/s")
    print(f"GripperEnv.step:              {stepped:,.0f} steps/s ({stepped / raw:.0%} of raw)")
    print(f"per-round env/raw ratio: min {ratios[0]:.0%}, median {statistics.median(ratios):.0%}")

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
