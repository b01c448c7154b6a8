"""What LeRobot's writer pays to append one episode's video to the camera's open file, by how
much that file already holds (issue 20: where the camera demos' time goes).

LeRobot 0.6.1 encodes each episode to a file of its own and appends it to the open video
file with ``concatenate_video_files``, which remuxes the whole open file, so an append costs
what the file holds. The file rolls over at ``video_files_size_in_mb`` (LeRobot's default
200 MB; ``StockDatasetWriter`` sets ``VIDEO_FILE_MB``). Here an episode of real frames (the
first episode of a camera dataset's video, re-encoded with LeRobot's default encoder
settings) is appended to files of 1 to N copies of it, and the sum over a piece of the
camera demos stage is projected from the fit (one process appends ``--episodes`` episodes).

Run alone: ``uv run python benchmarks/bench_video_append.py DATASET_DIR``
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import av
import numpy as np
from lerobot.configs.video import rgb_encoder_defaults
from lerobot.datasets.video_utils import concatenate_video_files

from pipeline.lerobot_io import VIDEO_FILE_MB


def first_frames(video: Path, n: int) -> list[np.ndarray]:
    with av.open(str(video)) as container:
        frames = []
        for frame in container.decode(video=0):
            frames.append(frame.to_ndarray(format="rgb24"))
            if len(frames) == n:
                return frames
    raise ValueError(f"{video}: fewer than {n} frames")


def encode(frames: list[np.ndarray], path: Path, fps: int) -> None:
    """``frames`` as an mp4 with LeRobot's default camera encoder settings."""
    config = rgb_encoder_defaults()
    with av.open(str(path), "w") as out:
        stream = out.add_stream(
            config.vcodec, rate=fps, options=config.get_codec_options(as_strings=True)
        )
        stream.height, stream.width = frames[0].shape[:2]
        stream.pix_fmt = config.pix_fmt
        for frame in frames:
            out.mux(stream.encode(av.VideoFrame.from_ndarray(frame, format="rgb24")))
        out.mux(stream.encode())


def append_seconds(base: Path, episode: Path, work: Path, rounds: int) -> float:
    times = []
    for _ in range(rounds):
        shutil.copy(base, work)
        started = time.perf_counter()
        concatenate_video_files([work, episode], work)
        times.append(time.perf_counter() - started)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("dataset", type=Path, help="a camera dataset (its first video file)")
    parser.add_argument("--length", type=int, default=17, help="frames per episode")
    parser.add_argument("--copies", type=int, nargs="+", default=[1, 100, 400, 1600, 2800])
    parser.add_argument("--episodes", type=int, default=2832, help="appends in one piece")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--fps", type=int, default=10)
    args = parser.parse_args()
    video = sorted((args.dataset / "videos").rglob("*.mp4"))[0]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        episode = tmp / "episode.mp4"
        encode(first_frames(video, args.length), episode, args.fps)
        episode_mb = episode.stat().st_size / 2**20
        rows = []
        for copies in args.copies:
            base = tmp / f"base{copies}.mp4"
            concatenate_video_files([episode] * copies, base)
            seconds = append_seconds(base, episode, tmp / "work.mp4", args.rounds)
            rows.append((copies, base.stat().st_size / 2**20, seconds))
    print(f"{video}: an episode of {args.length} frames is {episode_mb * 1024:.1f} KB")
    print(f"{'file holds (episodes)':>22} {'MB':>8} {'append (ms)':>12}")
    for copies, mb, seconds in rows:
        print(f"{copies:>22} {mb:>8.1f} {1e3 * seconds:>12.1f}")
    # an append's cost is about linear in what the file holds: fit it, sum it over a piece
    slope, intercept = np.polyfit([r[0] for r in rows], [r[2] for r in rows], 1)
    per_file = {
        "one growing file (LeRobot's 200 MB default is not reached)": args.episodes,
        f"files of {VIDEO_FILE_MB} MB (VIDEO_FILE_MB)": max(1, int(VIDEO_FILE_MB / episode_mb)),
    }
    for name, episodes_per_file in per_file.items():
        k = np.arange(args.episodes) % episodes_per_file
        print(f"{args.episodes} appends, {name}: {float((intercept + slope * k).sum()):.0f} s")


if __name__ == "__main__":
    main()
