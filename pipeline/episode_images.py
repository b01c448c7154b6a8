"""Camera frames as vision policies see them: decoded from a dataset's videos, then cropped
and resized once by the suite's ``policy_view`` (the gripper's: env.gripper.camera, the
centre crop), whole episodes a few thousand frames per decoder call.

Episode banks hold the policy's 100x100 view (uint8, 30 KB a frame) rather than the 300x220
camera frame (198 KB), so a training set of images fits in memory; the paper's random-crop
augmentation is therefore not applied (the test-time centre crop throughout).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq


def video_keys(root: Path) -> list[str]:
    info = json.loads((Path(root) / "meta" / "info.json").read_text())
    return [k for k, f in info["features"].items() if f["dtype"] == "video"]


# Frames decoded per call of LeRobot's decoder: it holds every camera frame of a call (198 KB
# each) and a (frames x frames) distance matrix of their timestamps, so one call over a whole
# video file needs memory quadratic in its length (94,807 frames: ~36 GB for the matrix).
FRAMES_PER_DECODE = 2048


def decode_groups(members: list[int], lengths: np.ndarray, limit: int) -> list[list[int]]:
    """``members`` (episodes of one file, in file order) in consecutive groups of whole
    episodes, each of at most ``limit`` frames unless one episode alone is longer."""
    groups: list[list[int]] = []
    size = 0
    for e in members:
        n = int(lengths[e])
        if groups and size + n <= limit:
            groups[-1].append(e)
            size += n
        else:
            groups.append([e])
            size = n
    return groups


def load_episode_images(
    root: Path,
    key: str,
    lengths: np.ndarray,
    horizon: int,
    policy_view: Callable,
    frames_per_decode: int = FRAMES_PER_DECODE,
) -> np.ndarray:
    """Every episode's frames of video ``key``, padded: (E, horizon, 3, 100, 100) uint8.
    Decoded ``frames_per_decode`` frames at a time (whole episodes), so the peak memory is
    the views plus one group's camera frames; each frame is the one a single call over the
    file would give (the decoder seeks to a keyframe and decodes forward)."""
    from lerobot.datasets.video_utils import decode_video_frames

    root = Path(root)
    info = json.loads((root / "meta" / "info.json").read_text())
    episodes = pq.read_table(sorted((root / "meta" / "episodes").glob("*/*.parquet"))).to_pydict()
    fps = info["fps"]
    begins = episodes[f"videos/{key}/from_timestamp"]
    out = np.zeros((len(lengths), horizon, 3, 100, 100), dtype=np.uint8)
    by_file: dict[tuple[int, int], list[int]] = {}
    files = zip(
        episodes[f"videos/{key}/chunk_index"], episodes[f"videos/{key}/file_index"], strict=True
    )
    for e, location in enumerate(files):
        by_file.setdefault(location, []).append(e)
    for (chunk, file), members in by_file.items():
        path = root / info["video_path"].format(video_key=key, chunk_index=chunk, file_index=file)
        members.sort(key=lambda e: begins[e])
        for group in decode_groups(members, lengths, frames_per_decode):
            stamps = [begins[e] + i / fps for e in group for i in range(int(lengths[e]))]
            frames = decode_video_frames(path, stamps, 0.5 / fps, backend="pyav", return_uint8=True)
            if len(frames) != len(stamps):
                raise ValueError(f"{path}: decoded {len(frames)} frames, expected {len(stamps)}")
            views = policy_view(frames)
            start = 0
            for e in group:
                n = int(lengths[e])
                out[e, :n] = views[start : start + n]
                start += n
    return out
