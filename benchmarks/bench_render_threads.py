"""Mesa's software renderer (llvmpipe, what ``MUJOCO_GL=egl`` uses without a GPU) at 1 or 2
rasterizer threads per process (``LP_NUM_THREADS``), with 1 and 2 processes rendering side
by side, as the vision stages do (issue 20: the camera is their cost).

Each process renders the gripper's 300x220 scene camera ``--frames`` times (one pose, no
reset: the render alone) after a warm-up; the figure is all processes' frames over the wall
time from the first start to the last end. Run alone:
``uv run python benchmarks/bench_render_threads.py``
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

RENDER = """
import sys, time
import gymnasium as gym
import env  # noqa: F401  (registers the wtl/ envs; sets MUJOCO_GL=egl)
camera = gym.make("wtl/Gripper-v0", obs_type="pixels_agent_pos")
camera.reset(seed=0)
renderer = camera.unwrapped.mujoco_renderer
for _ in range(10):
    renderer.render("rgb_array")
print("ready", flush=True)
sys.stdin.readline()  # every process starts rendering together
for _ in range(int(sys.argv[1])):
    renderer.render("rgb_array")
"""


def frames_per_second(processes: int, threads: int, frames: int) -> float:
    env = {**os.environ, "LP_NUM_THREADS": str(threads)}
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", RENDER, str(frames)],
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        for _ in range(processes)
    ]
    for proc in procs:
        assert proc.stdout.readline().strip() == "ready"
    started = time.perf_counter()
    for proc in procs:
        proc.stdin.write("go\n")
        proc.stdin.flush()
    for proc in procs:
        proc.wait()
        assert proc.returncode == 0
    return processes * frames / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=300, help="renders per process")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    print(f"{'processes':>9} {'LP_NUM_THREADS':>14} {'frames/s (all processes)':>26}")
    for processes in (1, 2):
        for threads in (1, 2):
            best = max(
                frames_per_second(processes, threads, args.frames) for _ in range(args.rounds)
            )
            print(f"{processes:>9} {threads:>14} {best:>26.1f}")


if __name__ == "__main__":
    main()
