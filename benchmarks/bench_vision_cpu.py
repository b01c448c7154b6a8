"""Where a vision episode's time goes on a CPU (issue 20): per frame, the env step, the
scene camera's render, the policy's view of it (crop and resize), and the keypoint encoder
(batch 1, as ``KeypointObservation`` calls it per sub-env, and batch 64); the spatial
autoencoder's training step; and the whole wrapped env step.

The vision_cpu preset's cost follows from these: every trial and meta-test episode pays the
wrapped step 50 times, every demo frame the render and (in ``encode_keypoints``) one
encoder call. Medians of ``--rounds`` rounds, one torch thread (as the stages run).
Run alone: ``uv run python benchmarks/bench_vision_cpu.py``
"""

from __future__ import annotations

import argparse
import copy
import itertools
import statistics
import time

import gymnasium as gym
import mujoco
import numpy as np
import torch
from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

import env  # noqa: F401  (registers the wtl/ envs; sets MUJOCO_GL=egl)
from env.gripper.camera import policy_view
from env.gripper.tasks import N_SETS, GripperTask
from pipeline.keypoint_encoder import KeypointObservation, encode_frames
from policies.blocks.spatial_autoencoder import SpatialAutoencoder


def rate(fn, n: int, rounds: int) -> float:
    """Median calls per second of ``fn`` over ``rounds`` rounds of ``n`` calls."""
    rates = []
    for _ in range(rounds):
        started = time.perf_counter()
        for _ in range(n):
            fn()
        rates.append(n / (time.perf_counter() - started))
    return statistics.median(rates)


def renderer_as_before(camera_env, shadow: bool):
    """The camera env's renderer, the same pose every call, on a copy of its model (the env's
    is the one every env of its object set shares) with the scene's render settings before
    commit 5d19f84 removed its shadow (``shadow``: a light that casts one into a 1,024 x
    1,024 map) and before the next one removed its 4x multisampling; set before the renderer
    makes its context, which sizes its buffers."""
    inner = camera_env.unwrapped
    model = copy.copy(inner.model)
    model.vis.quality.offsamples = 4
    if shadow:
        model.light_castshadow[:] = 1
        model.vis.quality.shadowsize = 1024
    data = mujoco.MjData(model)
    data.qpos[:] = inner.data.qpos
    mujoco.mj_forward(model, data)
    renderer = MujocoRenderer(
        model, data, None, inner.width, inner.height, 1000, None, "scene", None
    )
    return lambda: renderer.render("rgb_array")


def reset_to_another_object_set(camera_env):
    """A reset into a task of the next object set, then its first frame: what a camera
    episode pays when its sub-env's last task had other objects (a new model and context)."""
    sets = itertools.cycle(range(N_SETS))

    def reset():
        task = GripperTask("button", 1, next(sets), demo_slot=0, layout_seed=0)
        camera_env.reset(options={"task": task})

    return reset


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=100, help="calls per round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--keypoints", type=int, default=16)
    args = parser.parse_args()
    torch.set_num_threads(1)
    n, rounds = args.frames, args.rounds
    state_env = gym.make("wtl/Gripper-v0")
    camera_env = gym.make("wtl/Gripper-v0", obs_type="pixels_agent_pos")
    state_env.reset(seed=0)
    obs, _ = camera_env.reset(seed=0)
    low, high = state_env.action_space.low, state_env.action_space.high
    action = (low + high) / 2
    frame = np.ascontiguousarray(obs["pixels"])[None]
    view = policy_view(frame)
    views = np.repeat(view, 64, axis=0)
    torch.manual_seed(0)
    model = SpatialAutoencoder(keypoints=args.keypoints).eval()
    wrapped = KeypointObservation(
        gym.make("wtl/Gripper-v0", obs_type="pixels_agent_pos"), model, policy_view
    )
    wrapped.reset(seed=0)
    plain = lambda: camera_env.unwrapped.mujoco_renderer.render("rgb_array")  # noqa: E731
    multisampled = renderer_as_before(camera_env, shadow=False)
    shadowed = renderer_as_before(camera_env, shadow=True)

    def step(e):
        def go():
            _, _, terminated, truncated, _ = e.step(action)
            if terminated or truncated:
                e.reset()

        return go

    trainer = SpatialAutoencoder(keypoints=args.keypoints)
    optimizer = torch.optim.Adam(trainer.parameters(), lr=1e-3)
    batch = torch.rand(32, 3, 3, 100, 100)

    def train_step():
        loss, _ = trainer.loss(batch, 1.0)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()

    rows = [
        ("env step, state observations", rate(step(state_env), n, rounds), "steps/s"),
        ("env step + 300x220 render", rate(step(camera_env), n, rounds), "steps/s"),
        ("300x220 render alone", rate(plain, n, rounds), "frames/s"),
        ("the same with 4x multisampling (before)", rate(multisampled, n, rounds), "frames/s"),
        ("the same with the shadow too (before 5d19f84)", rate(shadowed, n, rounds), "frames/s"),
        (
            "reset to another object set + its first frame",
            rate(reset_to_another_object_set(camera_env), max(1, n // 5), rounds),
            "resets/s",
        ),
        (
            "policy view (crop + resize to 100x100)",
            rate(lambda: policy_view(frame), n, rounds),
            "frames/s",
        ),
        (
            "keypoint encoder, batch 1",
            rate(lambda: encode_frames(model, view), n, rounds),
            "frames/s",
        ),
        (
            "keypoint encoder, batch 64",
            64 * rate(lambda: encode_frames(model, views), max(1, n // 10), rounds),
            "frames/s",
        ),
        (
            "KeypointObservation env step (all of the above)",
            rate(step(wrapped), n, rounds),
            "steps/s",
        ),
        (
            "autoencoder training step, 32 windows x 3 frames",
            rate(train_step, max(1, n // 20), rounds),
            "steps/s",
        ),
    ]
    print(
        f"torch {torch.__version__}, 1 thread, {args.keypoints} keypoints, medians of "
        f"{rounds} rounds"
    )
    for name, value, unit in rows:
        print(f"{name:<52} {value:9.1f} {unit}")


if __name__ == "__main__":
    main()
