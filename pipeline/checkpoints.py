"""Reading the checkpoints the training stages write: one LeRobot policy dir per seed."""

from __future__ import annotations

import re
from pathlib import Path

from policies.factory import PolicyLoadError, load_policy

SEED_DIR = re.compile(r"seed_(\d+)$")
SNAPSHOT_DIR = re.compile(r"step_(\d+)$")


def seed_paths(root: Path) -> dict[int, Path]:
    """{seed: policy dir} of a training stage's output; a plain policy dir counts as seed 0."""
    root = Path(root)
    found = {int(m.group(1)): p for p in root.iterdir() if (m := SEED_DIR.match(p.name))}
    if found:
        return dict(sorted(found.items()))
    if (root / "config.json").is_file():
        return {0: root}
    raise PolicyLoadError(f"{root}: not a policy checkpoint (no config.json, no seed_*/)")


def snapshot_paths(policy_dir: Path) -> dict[int, Path]:
    """{training step: policy dir} of a seed's learning-curve snapshots."""
    root = Path(policy_dir) / "snapshots"
    if not root.is_dir():
        return {}
    found = {int(m.group(1)): p for p in root.iterdir() if (m := SNAPSHOT_DIR.match(p.name))}
    return dict(sorted(found.items()))


def resolve_device(name: str) -> str:
    """``auto``: the GPU when one is present, else the CPU."""
    if name == "auto":
        import torch

        return "cuda" if torch.cuda.is_available() else "cpu"
    return name


def load_seeds(root: Path, expected: str, device: str | None = None) -> dict[int, object]:
    device = resolve_device(device) if device else None
    return {seed: load_policy(path, expected, device) for seed, path in seed_paths(root).items()}
