"""Camera frames as vision policies see them: decoded from a dataset's videos, or taken from
image observations, then cropped and resized once (env.gripper.camera, the centre crop).

Episode banks hold the policy's 100x100 view (uint8, 30 KB a frame) rather than the 300x220
camera frame (198 KB), so a training set of images fits in memory; the paper's random-crop
augmentation is therefore not applied (the test-time centre crop throughout).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import torch

from env.gripper.camera import crop_and_resize

CHUNK = 256  # frames resized per call (bounds the float32 working memory)


def video_keys(root: Path) -> list[str]:
    info = json.loads((Path(root) / "meta" / "info.json").read_text())
    return [k for k, f in info["features"].items() if f["dtype"] == "video"]


def policy_view(frames: np.ndarray | torch.Tensor) -> np.ndarray:
    """(N, H, W, 3) or (N, 3, H, W) uint8 camera frames -> (N, 3, 100, 100) uint8."""
    frames = torch.as_tensor(np.asarray(frames))
    if frames.shape[-1] == 3:
        frames = frames.permute(0, 3, 1, 2)
    out = []
    for start in range(0, len(frames), CHUNK):
        view = crop_and_resize(frames[start : start + CHUNK])
        out.append((view * 255.0).round().clamp(0, 255).to(torch.uint8).numpy())
    return np.concatenate(out) if out else np.zeros((0, 3, 100, 100), np.uint8)


def load_episode_images(root: Path, key: str, lengths: np.ndarray, horizon: int) -> np.ndarray:
    """Every episode's frames of video ``key``, padded: (E, horizon, 3, 100, 100) uint8."""
    from lerobot.datasets.video_utils import decode_video_frames

    root = Path(root)
    info = json.loads((root / "meta" / "info.json").read_text())
    episodes = pq.read_table(sorted((root / "meta" / "episodes").glob("*/*.parquet"))).to_pydict()
    fps = info["fps"]
    out = np.zeros((len(lengths), horizon, 3, 100, 100), dtype=np.uint8)
    by_file: dict[tuple[int, int], list[int]] = {}
    files = zip(
        episodes[f"videos/{key}/chunk_index"], episodes[f"videos/{key}/file_index"], strict=True
    )
    for e, location in enumerate(files):
        by_file.setdefault(location, []).append(e)
    for (chunk, file), members in by_file.items():
        path = root / info["video_path"].format(video_key=key, chunk_index=chunk, file_index=file)
        stamps = [
            episodes[f"videos/{key}/from_timestamp"][e] + i / fps
            for e in members
            for i in range(int(lengths[e]))
        ]
        frames = decode_video_frames(path, stamps, 0.5 / fps, backend="pyav", return_uint8=True)
        if len(frames) != len(stamps):
            raise ValueError(f"{path}: decoded {len(frames)} frames, expected {len(stamps)}")
        views = policy_view(frames)
        start = 0
        for e in members:
            n = int(lengths[e])
            out[e, :n] = views[start : start + n]
            start += n
    return out
