"""The picture in docs/gripper.md: first and last frames of one expert episode per family.

Run: uv run python benchmarks/render_gripper_scene.py [--out docs/images/gripper_scene.png]
"""

from __future__ import annotations

import argparse

import numpy as np
from PIL import Image

from env.gripper.env import GripperEnv
from env.gripper.expert import GripperExpert, Style
from env.gripper.tasks import FAMILIES, task_suite


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default="docs/images/gripper_scene.png")
    args = parser.parse_args()
    env = GripperEnv(obs_type="pixels_agent_pos")
    suite = [t for _, t in task_suite()]
    columns = []
    for family in FAMILIES:
        task = next(t for t in suite if t.family == family and t.object_set == 3)
        obs, _ = env.reset(seed=1, options={"task": task})
        first, style = obs["pixels"], Style.sample(np.random.default_rng(1))
        for _ in range(50):
            obs, _, terminated, _, _ = env.step(GripperExpert().act(env.state(), task, style))
            if terminated:
                break
        columns.append(np.concatenate([first, obs["pixels"]], axis=0))
    Image.fromarray(np.concatenate(columns, axis=1)).save(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
