"""Camera-dataset write throughput: LeRobot's writer with its streaming video encoder (what
`StockDatasetWriter` uses) against its default path (a PNG file per frame, then the episode's
video encoded from them in ``save_episode``), on the same frames; and whether the videos are
the same bytes.

Frames are 300x220 noise shifted a few pixels per step (the camera demos' size; noise is a
hard case for the encoder). Run: uv run python benchmarks/bench_video_writer.py
"""

from __future__ import annotations

import argparse
import hashlib
import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline.lerobot_io import StockDatasetWriter

KEY = "observation.images.scene"


def episodes(n: int, length: int, height: int = 220, width: int = 300) -> list[dict]:
    base = np.random.default_rng(0).integers(0, 255, (height, width, 3), dtype=np.uint8)
    return [
        {
            KEY: np.stack([np.roll(base, 3 * t + e, axis=1) for t in range(length)]),
            "observation.state": np.zeros((length, 4), np.float32),
        }
        for e in range(n)
    ]


def write(root: Path, data: list[dict], streaming: bool) -> tuple[float, str]:
    """Seconds to write and finalize, and the video's sha256."""
    height, width = data[0][KEY].shape[1:3]
    features = {
        KEY: {
            "dtype": "video",
            "shape": (height, width, 3),
            "names": ["height", "width", "channels"],
        },
        "observation.state": {"dtype": "float32", "shape": (4,), "names": None},
    }
    start = time.perf_counter()
    writer = StockDatasetWriter(
        root, "bench/video", 10, features, videos=True, streaming_encoding=streaming
    )
    for frames in data:
        writer.add_episode(frames, "a task")
    writer.finalize()
    seconds = time.perf_counter() - start
    (video,) = (root / "videos").rglob("*.mp4")
    return seconds, hashlib.sha256(video.read_bytes()).hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--length", type=int, default=17)  # the camera demos' mean length
    args = parser.parse_args()
    data = episodes(args.episodes, args.length)
    frames = args.episodes * args.length
    with tempfile.TemporaryDirectory() as tmp:
        results = {}
        for name, streaming in (("png then encode", False), ("streamed", True)):
            results[name] = write(Path(tmp) / name.replace(" ", "_"), data, streaming)
            seconds, digest = results[name]
            print(f"{name:16s} {frames} frames {seconds:6.2f} s {frames / seconds:7.1f} frames/s")
    digests = {digest for _, digest in results.values()}
    print("same video bytes" if len(digests) == 1 else f"videos differ: {digests}")


if __name__ == "__main__":
    main()
