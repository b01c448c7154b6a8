"""State-dataset write throughput: our StateDatasetWriter vs LeRobot's add_frame/save_episode.

Both write the same frames (reacher-shaped: 12-D state, 2-D action, reward, done, task
facts) in one process, after imports are warm. Run: uv run python benchmarks/bench_writer.py
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline.lerobot_io import StateDatasetWriter, StockDatasetWriter, load_dataset
from pipeline.suites.reacher import reacher_features


def episodes(n: int, length: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    features = reacher_features()
    out = []
    for e in range(n):
        frames = {}
        for key, spec in features.items():
            shape = (length, *spec["shape"])
            if spec["dtype"] == "bool":
                frames[key] = rng.random(shape) < 0.5
            elif spec["dtype"] == "int64":
                frames[key] = np.full(shape, e // 2, dtype=np.int64)
            else:
                frames[key] = rng.standard_normal(shape).astype(np.float32)
        out.append((frames, f"task {e // 2}"))
    return features, out


def write(cls, root: Path, features, data) -> float:
    started = time.perf_counter()
    writer = cls(root, "bench/ds", 50, features)
    for frames, task in data:
        writer.add_episode(frames, task)
    writer.finalize()
    return time.perf_counter() - started


def episodes_table(root: Path, features) -> tuple[float, float]:
    """Seconds to write the episodes table of the dataset at ``root`` again: in one go
    (the fast writer's ``_write_episodes_table``) and episode by episode through LeRobot's
    ``_save_episode_metadata`` (what the fast writer called before); the same bytes."""
    import pyarrow.parquet as pq

    from pipeline.lerobot_io import _lerobot

    table = root / "meta" / "episodes" / "chunk-000" / "file-000.parquet"
    rows = pq.read_table(table).to_pylist()
    for row in rows:  # as the writer holds them: stats as numpy vectors
        row.update({k: np.asarray(v) for k, v in row.items() if k.startswith("stats/")})
    bulk = StateDatasetWriter(root.parent / "bulk", "bench/ds", 50, features)
    started = time.perf_counter()
    bulk._write_episodes_table(rows)
    in_one_go = time.perf_counter() - started
    meta = _lerobot()["Metadata"].create(
        repo_id="bench/ds",
        fps=50,
        features=features,
        root=root.parent / "per_episode",
        use_videos=False,
        metadata_buffer_size=1_000_000,
    )
    started = time.perf_counter()
    for row in rows:
        meta._save_episode_metadata({k: v for k, v in row.items() if not k.startswith("meta/")})
    meta.finalize()
    per_episode = time.perf_counter() - started
    same = (root.parent / "bulk" / table.relative_to(root)).read_bytes() == (
        root.parent / "per_episode" / table.relative_to(root)
    ).read_bytes()
    assert same, "the two episodes tables differ"
    return in_one_go, per_episode


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--length", type=int, default=50)
    args = parser.parse_args()
    features, data = episodes(args.episodes, args.length)
    frames = args.episodes * args.length
    tmp = Path(tempfile.mkdtemp())
    try:
        write(StateDatasetWriter, tmp / "warmup", features, data[:4])  # imports, caches
        write(StockDatasetWriter, tmp / "warmup_stock", features, data[:4])
        fast = write(StateDatasetWriter, tmp / "fast", features, data)
        stock = write(StockDatasetWriter, tmp / "stock", features, data)
        assert len(load_dataset(tmp / "fast")) == len(load_dataset(tmp / "stock")) == frames
        in_one_go, per_episode = episodes_table(tmp / "fast", features)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{args.episodes} episodes x {args.length} frames, {len(features)} features")
    print(f"StateDatasetWriter : {frames / fast:10.0f} frames/s ({fast:.2f} s)")
    print(f"LeRobot add_frame  : {frames / stock:10.0f} frames/s ({stock:.2f} s)")
    print(f"speed-up           : {stock / fast:10.1f}x")
    print(
        f"episodes table     : {in_one_go:.3f} s in one go, {per_episode:.3f} s episode by "
        f"episode through LeRobot's metadata buffer ({per_episode / in_one_go:.1f}x; same bytes)"
    )


if __name__ == "__main__":
    main()
