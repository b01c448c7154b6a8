"""How fast a camera dataset's frames come back (issue 20: the keypoint encoder and the
keypoint demos stage each decode the demos' whole video before they start).

Times LeRobot's pyav decoder (and its torchcodec one, pixels compared) on a dataset's
first ``--frames`` video frames, then the suite's policy view (crop + resize to the
policies' 100x100) on them, then ``load_episode_images`` (the stages' loader: decoder calls
of whole episodes, ``FRAMES_PER_DECODE`` frames at most) on the whole dataset unless
``--no-all``. Run alone, on a camera demos dataset:
``uv run python benchmarks/bench_decode.py OUT/gripper_demos/<version>``
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch
from lerobot.datasets.video_utils import decode_video_frames

from pipeline.episode_images import load_episode_images, video_keys
from pipeline.lerobot_io import episode_bounds, read_columns
from pipeline.suites import get_suite
from pipeline.tasks import read_tasks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dataset", type=Path, help="a demos dataset with the scene camera")
    parser.add_argument("--frames", type=int, default=2048)
    parser.add_argument("--no-all", action="store_true", help="skip the whole-dataset load")
    args = parser.parse_args()
    root = args.dataset
    info = json.loads((root / "meta" / "info.json").read_text())
    key = video_keys(root)[0]
    path = root / info["video_path"].format(video_key=key, chunk_index=0, file_index=0)
    fps = info["fps"]
    view = get_suite(read_tasks(root)[0]["env_id"]).policy_view

    stamps = [i / fps for i in range(args.frames)]
    started = time.perf_counter()
    frames = decode_video_frames(path, stamps, 0.5 / fps, backend="pyav", return_uint8=True)
    decoded = time.perf_counter()
    view(frames)
    viewed = time.perf_counter()
    rate = args.frames / (decoded - started)
    print(f"decode (pyav, the stages'): {rate:.1f} frames/s ({path.name})")
    print(f"policy view: {args.frames / (viewed - decoded):.1f} frames/s")
    # LeRobot's other backend, on the same frames: is it faster, and are its pixels the same?
    started = time.perf_counter()
    other = decode_video_frames(path, stamps, 0.5 / fps, backend="torchcodec", return_uint8=True)
    seconds = time.perf_counter() - started
    same = torch.equal(frames, other)
    print(f"decode (torchcodec): {args.frames / seconds:.1f} frames/s, same pixels: {same}")
    if not args.no_all:
        episodes = read_columns(root, ["episode_index"])["episode_index"]
        _, lengths = episode_bounds(episodes)
        started = time.perf_counter()
        load_episode_images(root, key, lengths, int(lengths.max()), view)
        seconds = time.perf_counter() - started
        print(f"load_episode_images: {lengths.sum()} frames in {seconds:.1f} s")


if __name__ == "__main__":
    main()
