"""Writing and reading our LeRobot v3.0 datasets.

``StateDatasetWriter`` writes whole episodes of state-only data (no images) about 10x faster
than ``LeRobotDataset.add_frame``/``save_episode``: the stock writer builds a
``datasets.Dataset`` and maps ``embed_images`` over every row of every episode, which is most
of its time when there are no images (see docs/datasets.md). We reuse LeRobot's own pieces
for everything that defines the format -- ``LeRobotDatasetMetadata`` (info.json, tasks,
episodes parquet), ``aggregate_stats``, the HF feature schema -- and only write the data
parquet ourselves, in bulk, with the episode stats of ``pipeline.episode_stats``. A test
writes the same frames both ways and checks that stock ``LeRobotDataset`` loads identical
items and stats.

Datasets with images go through the stock writer (``StockDatasetWriter``), where image
encoding dominates anyway.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from pipeline.episode_stats import many_episode_stats

DEFAULT_KEYS = ("timestamp", "frame_index", "episode_index", "index", "task_index")


def _lerobot():
    # Imported lazily: lerobot pulls in torch, which `wtl status` does not need.
    from lerobot.datasets.compute_stats import aggregate_stats
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
    from lerobot.datasets.feature_utils import get_hf_features_from_features
    from lerobot.datasets.io_utils import write_info, write_stats
    from lerobot.datasets.utils import DEFAULT_EPISODES_PATH, update_chunk_file_indices

    return {
        "episodes_path": DEFAULT_EPISODES_PATH,
        "aggregate_stats": aggregate_stats,
        "Metadata": LeRobotDatasetMetadata,
        "hf_features": get_hf_features_from_features,
        "write_info": write_info,
        "write_stats": write_stats,
        "next_file": update_chunk_file_indices,
    }


def validate_episode(frames: dict[str, np.ndarray], features: dict[str, dict]) -> int:
    """Check an episode's arrays against the feature spec; return its length."""
    user_keys = [k for k in features if k not in DEFAULT_KEYS]
    missing = [k for k in user_keys if k not in frames]
    extra = [k for k in frames if k not in features]
    if missing or extra:
        raise ValueError(f"episode features mismatch: missing {missing}, unexpected {extra}")
    lengths = {k: len(frames[k]) for k in user_keys}
    if len(set(lengths.values())) != 1:
        raise ValueError(f"episode features have different lengths: {lengths}")
    length = next(iter(lengths.values()))
    if length < 1:
        raise ValueError("an episode needs at least one frame")
    for key in user_keys:
        spec, value = features[key], np.asarray(frames[key])
        if spec["dtype"] in ("image", "video", "string"):
            raise ValueError(f"{key}: dtype {spec['dtype']} needs StockDatasetWriter")
        if value.dtype != np.dtype(spec["dtype"]):
            raise ValueError(f"{key}: dtype {value.dtype}, feature says {spec['dtype']}")
        shape = tuple(spec["shape"])
        if value.shape[1:] != shape and not (shape == (1,) and value.ndim == 1):
            raise ValueError(f"{key}: per-frame shape {value.shape[1:]}, feature says {shape}")
    return length


class StateDatasetWriter:
    """Collect whole episodes, then write a LeRobot v3.0 dataset in one go at ``finalize``.

    Usage::

        writer = StateDatasetWriter(root, repo_id, fps, features)
        writer.add_episode({"observation.state": obs, "action": act, ...}, task="...")
        writer.finalize()
    """

    def __init__(
        self,
        root: Path,
        repo_id: str,
        fps: int,
        features: dict[str, dict],
        robot_type: str | None = None,
    ):
        lr = _lerobot()
        self.root = _fresh_root(root)
        # A large metadata buffer: the episodes parquet is written once at the end.
        self.meta = lr["Metadata"].create(
            repo_id=repo_id,
            fps=fps,
            features=features,
            root=self.root,
            robot_type=robot_type,
            use_videos=False,
            metadata_buffer_size=1_000_000,
        )
        self._episodes: list[tuple[dict[str, np.ndarray], str]] = []
        self._finalized = False

    @property
    def features(self) -> dict[str, dict]:
        return self.meta.features

    @property
    def num_episodes(self) -> int:
        return len(self._episodes)

    def add_episode(self, frames: dict[str, np.ndarray], task: str) -> None:
        length = validate_episode(frames, self.features)
        arrays = {}
        for key, value in frames.items():
            value = np.asarray(value)
            if tuple(self.features[key]["shape"]) == (1,):
                value = value.reshape(length)  # scalar columns, as the stock writer stores them
            arrays[key] = value
        self._episodes.append((arrays, task))

    def finalize(self, splits: dict[str, str] | None = None) -> None:
        if self._finalized:
            return
        if not self._episodes:
            raise ValueError(f"{self.root}: no episodes to write")
        lr = _lerobot()
        meta = self.meta
        tasks_in_order = list(dict.fromkeys(task for _, task in self._episodes))
        meta.save_episode_tasks(tasks_in_order)  # same indices as first-appearance order
        task_index = {task: i for i, task in enumerate(tasks_in_order)}

        schema = lr["hf_features"](meta.features).arrow_schema
        bytes_per_frame = sum(_feature_bytes(spec) for spec in meta.features.values())
        frames_per_file = max(1, int(meta.data_files_size_in_mb * 1024**2 / bytes_per_frame))

        all_columns, total = [], 0
        for episode_index, (arrays, task) in enumerate(self._episodes):
            length = len(next(iter(arrays.values())))
            frame_index = np.arange(length, dtype=np.int64)
            all_columns.append(
                {
                    **arrays,
                    # float64 like the stock writer's python floats (matters for the stats)
                    "timestamp": frame_index / meta.fps,
                    "frame_index": frame_index,
                    "episode_index": np.full(length, episode_index, dtype=np.int64),
                    "index": np.arange(total, total + length, dtype=np.int64),
                    "task_index": np.full(length, task_index[task], dtype=np.int64),
                }
            )
            total += length
        all_stats = many_episode_stats(all_columns, meta.features)

        chunk, file, start_of_file = 0, 0, 0
        pending: list[pa.Table] = []  # the current data file's episodes, written in one go
        rows: list[dict[str, Any]] = []  # the episodes table, written in one go at the end
        total = 0
        for episode_index, ((_, task), columns, stats) in enumerate(
            zip(self._episodes, all_columns, all_stats, strict=True)
        ):
            length = len(columns["index"])
            if pending and total - start_of_file + length > frames_per_file:
                self._write_data_file(chunk, file, pending, schema)
                pending = []
                chunk, file = lr["next_file"](chunk, file, meta.chunks_size)
                start_of_file = total
            pending.append(
                pa.Table.from_arrays(
                    [_arrow_column(columns[f.name], f.type) for f in schema], schema=schema
                )
            )
            episode = {
                "episode_index": episode_index,
                "tasks": [task],
                "length": length,
                "data/chunk_index": chunk,
                "data/file_index": file,
                "dataset_from_index": total,
                "dataset_to_index": total + length,
            }
            episode.update(_flatten({"stats": stats}))
            # where LeRobot's buffered writer puts every episode of a new dataset whose
            # buffer is flushed once: the first episodes file
            episode["meta/episodes/chunk_index"] = 0
            episode["meta/episodes/file_index"] = 0
            rows.append(episode)
            total += length
        self._write_data_file(chunk, file, pending, schema)
        self._write_episodes_table(rows)
        meta.info.total_episodes = len(self._episodes)
        meta.info.total_frames = total
        meta.info.total_tasks = len(meta.tasks)
        meta.info.splits = splits or {"train": f"0:{len(self._episodes)}"}
        meta.stats = lr["aggregate_stats"](all_stats)
        lr["write_info"](meta.info, self.root)
        lr["write_stats"](meta.stats, self.root)
        meta.finalize()
        sort_stats(self.root)
        self._finalized = True
        self._episodes.clear()

    def _write_episodes_table(self, rows: list[dict[str, Any]]) -> None:
        """``meta/episodes/chunk-000/file-000.parquet`` as LeRobot's ``_save_episode_metadata``
        and ``_flush_metadata_buffer`` write it (the same columns, types and bytes), built
        column by column: a stats column of equal-length vectors becomes one arrow list
        array from a stacked numpy array instead of a python list per episode."""
        columns = {key: _episodes_column([row[key] for row in rows]) for key in rows[0]}
        path = self.root / _lerobot()["episodes_path"].format(chunk_index=0, file_index=0)
        path.parent.mkdir(parents=True, exist_ok=True)
        table = pa.Table.from_pydict(columns)
        with pq.ParquetWriter(
            path, schema=table.schema, compression="snappy", use_dictionary=True
        ) as writer:
            writer.write_table(table)

    def _write_data_file(self, chunk: int, file: int, tables: list[pa.Table], schema) -> None:
        path = self.root / self.meta.data_path.format(chunk_index=chunk, file_index=file)
        path.parent.mkdir(parents=True, exist_ok=True)
        with pq.ParquetWriter(path, schema=schema, compression="snappy", use_dictionary=True) as w:
            w.write_table(pa.concat_tables(tables))


# numpy kinds as python's ``tolist`` gives them, and the arrow type from_pydict infers
_LIST_ITEM = {
    "f": (np.float64, pa.float64()),
    "i": (np.int64, pa.int64()),
    "u": (np.int64, pa.int64()),
    "b": (np.bool_, pa.bool_()),
}


def _episodes_column(values: list) -> pa.Array | list:
    """One column of the episodes table: 1-D numpy vectors of one length and kind as the
    ``list<item>`` array that ``pa.Table.from_pydict`` makes of their ``tolist()`` (without
    the python lists); anything else as the python values LeRobot's writer gives it."""
    first = values[0]
    if (
        isinstance(first, np.ndarray)
        and first.ndim == 1
        and first.dtype.kind in _LIST_ITEM
        and all(isinstance(v, np.ndarray) and v.shape == first.shape for v in values)
        and all(v.dtype.kind == first.dtype.kind for v in values)
    ):
        dtype, item = _LIST_ITEM[first.dtype.kind]
        flat = pa.array(np.stack(values).astype(dtype).reshape(-1), type=item)
        offsets = pa.array(np.arange(len(values) + 1, dtype=np.int32) * len(first))
        return pa.ListArray.from_arrays(offsets, flat)
    return [v.tolist() if isinstance(v, np.ndarray) else v for v in values]


def constant_column(value, length: int, dtype) -> np.ndarray:
    """A (length, 1) per-frame column holding one value (task ids, seeds, returns...)."""
    return np.full((length, 1), value, dtype=dtype)


def _fresh_root(root: Path) -> Path:
    """LeRobot refuses to create into an existing dir; the runner hands us an empty one."""
    root = Path(root)
    if root.is_dir() and not any(root.iterdir()):
        root.rmdir()
    return root


def _feature_bytes(spec: dict) -> int:
    if spec["dtype"] in ("image", "video", "string"):
        return 0
    return int(np.dtype(spec["dtype"]).itemsize * np.prod(spec["shape"]))


def _arrow_column(values: np.ndarray, arrow_type: pa.DataType) -> pa.Array:
    if values.ndim == 1:
        return pa.array(values, type=arrow_type)
    leaf = arrow_type
    while pa.types.is_fixed_size_list(leaf):
        leaf = leaf.value_type
    flat = pa.array(values.reshape(-1), type=leaf)
    column = flat
    for size in reversed(values.shape[1:]):
        column = pa.FixedSizeListArray.from_arrays(column, size)
    return column


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    out = {}
    for key, value in d.items():
        name = f"{prefix}/{key}" if prefix else key
        if isinstance(value, dict):
            out.update(_flatten(value, name))
        else:
            out[name] = value
    return out


@contextlib.contextmanager
def scheduling_kept() -> Iterator[None]:
    """The calling thread's scheduling policy as it was, whatever runs inside. SVT-AV1,
    LeRobot's default video encoder (libsvtav1), switches the thread that opens an encoder
    to real-time SCHED_FIFO 99 where the process may (root: containers, CI), and every process
    started from that thread afterwards inherits it: a busy real-time process (a worker, a
    browser, a viewer) then starves everything else on the machine."""
    if not hasattr(os, "sched_getscheduler"):  # not Linux: nothing to keep
        yield
        return
    policy, param = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        yield
    finally:
        if (os.sched_getscheduler(0), os.sched_getparam(0)) != (policy, param):
            os.sched_setscheduler(0, policy, param)


# Frames LeRobot's streaming video encoder may hold per camera. Its queue drops a frame (with a
# log warning only) when full, and we hand over a whole episode at once, so a longer episode
# is refused instead (~200 MB a camera at 300x220).
STREAMING_QUEUE_FRAMES = 1024

# The size at which a camera's video goes on in a new file. LeRobot appends each episode to
# the open file by remuxing the whole file, so an append costs what the file holds: at its
# default (200 MB) a camera-demos piece's appends grew with every episode (docs/vision.md)
VIDEO_FILE_MB = 10


class StockDatasetWriter:
    """LeRobot's own writer, frame by frame (used for image datasets and as a reference).

    Videos use LeRobot's streaming encoder (``streaming_encoding``): frames go to the AV1
    encoder as they are added, not through a PNG file each and a second pass at
    ``save_episode`` (2.6x the frames/s, the same video bytes; docs/vision.md). It computes
    the camera's stats over every pixel rather than from sampled frames. A video file holds
    up to ``VIDEO_FILE_MB``, so appending an episode costs at most that file's remux."""

    def __init__(
        self, root: Path, repo_id: str, fps: int, features: dict, videos: bool = False, **kwargs
    ):
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        if videos:
            kwargs = {
                "streaming_encoding": True,
                "encoder_queue_maxsize": STREAMING_QUEUE_FRAMES,
                "video_files_size_in_mb": VIDEO_FILE_MB,
                **kwargs,
            }
        self.max_frames = kwargs.get("encoder_queue_maxsize") if videos else None
        self.dataset = LeRobotDataset.create(
            repo_id, fps=fps, features=features, root=_fresh_root(root), use_videos=videos, **kwargs
        )

    def add_episode(self, frames: dict[str, np.ndarray], task: str) -> None:
        length = len(next(iter(frames.values())))
        if self.max_frames is not None and length > self.max_frames:
            raise ValueError(
                f"{self.dataset.root}: an episode of {length} frames is longer than the video "
                f"encoder's queue ({self.max_frames} frames, STREAMING_QUEUE_FRAMES): its "
                "frames would be dropped"
            )
        shapes = {k: tuple(self.dataset.features[k]["shape"]) for k in frames}
        for t in range(length):
            frame = {}
            for key, values in frames.items():
                value = np.asarray(values[t])
                frame[key] = value.reshape(1) if shapes[key] == (1,) and value.ndim == 0 else value
            frame["task"] = task
            # the first frame starts the episode's encoder (LeRobot's add_frame)
            with scheduling_kept() if t == 0 else contextlib.nullcontext():
                self.dataset.add_frame(frame)
        with scheduling_kept():  # the episode's videos are finished here
            self.dataset.save_episode()

    @property
    def num_episodes(self) -> int:
        return self.dataset.meta.total_episodes

    def finalize(self, splits: dict[str, str] | None = None) -> None:
        with scheduling_kept():  # and any still batched, here
            self.dataset.finalize()
        if splits:  # LeRobot's writer knows only "train"; add the meta splits to info.json
            meta = self.dataset.meta
            meta.info.splits = splits
            _lerobot()["write_info"](meta.info, meta.root)
        sort_stats(self.dataset.meta.root)


def merge_datasets(
    pieces: Sequence[Path], root: Path, repo_id: str, splits: dict[str, str]
) -> None:
    """One dataset at ``root`` from datasets written piece by piece (the pieces' episodes in
    order), by LeRobot's own ``aggregate_datasets``: videos are remuxed, not re-encoded, so
    every decoded frame is the piece's. ``splits`` replaces the one "train" range it writes."""
    from lerobot.datasets.aggregate import aggregate_datasets
    from lerobot.datasets.io_utils import load_info

    first = load_info(Path(pieces[0]))
    aggregate_datasets(
        [repo_id] * len(pieces),
        repo_id,
        roots=[Path(p) for p in pieces],
        aggr_root=_fresh_root(root),
        data_files_size_in_mb=first.data_files_size_in_mb,
        video_files_size_in_mb=first.video_files_size_in_mb,
        chunk_size=first.chunks_size,
    )
    info = load_info(Path(root))
    info.splits = splits
    _lerobot()["write_info"](info, Path(root))
    # the aggregation writes data files through pandas (variable-length lists, no HF
    # features in the file's metadata): back to the schema LeRobot's writer gives them
    schema = _lerobot()["hf_features"](info.features).arrow_schema
    for path in sorted(Path(root).glob("data/chunk-*/file-*.parquet")):
        table = pq.read_table(path).select(schema.names).cast(schema)
        with pq.ParquetWriter(path, schema=schema, compression="snappy", use_dictionary=True) as w:
            w.write_table(table)
    _restate_renumbered_stats(Path(root), info.features)


# the columns a merge renumbers; LeRobot 0.6.1's aggregation keeps the pieces' own stats of
# them (lerobot#3508, fixed after 0.6.1 by lerobot#4276)
RENUMBERED = ("episode_index", "index", "task_index")


def _restate_renumbered_stats(root: Path, features: dict) -> None:
    """The per-episode and dataset stats of ``RENUMBERED`` from the merged data, as a
    one-piece writer computes them (``stats.json`` written with sorted keys, as
    ``sort_stats`` leaves it)."""
    data = read_columns(root, RENUMBERED)
    starts, lengths = episode_bounds(data["episode_index"])
    per_episode = many_episode_stats(
        [{k: data[k][s : s + n] for k in RENUMBERED} for s, n in zip(starts, lengths, strict=True)],
        {k: features[k] for k in RENUMBERED},
    )
    for path in sorted(root.glob("meta/episodes/chunk-*/file-*.parquet")):
        table = pq.read_table(path)
        episodes = table.column("episode_index").to_numpy()
        for key in RENUMBERED:
            for stat in per_episode[0][key]:
                name = f"stats/{key}/{stat}"
                column = pa.array(
                    [per_episode[e][key][stat].tolist() for e in episodes],
                    type=table.schema.field(name).type,
                )
                table = table.set_column(table.schema.get_field_index(name), name, column)
        pq.write_table(table, path)
    path = root / "meta" / "stats.json"
    stats = json.loads(path.read_text())
    merged = _lerobot()["aggregate_stats"]([{k: e[k] for k in RENUMBERED} for e in per_episode])
    for key in RENUMBERED:
        stats[key] = {stat: np.asarray(value).tolist() for stat, value in merged[key].items()}
    path.write_text(json.dumps(stats, indent=4, sort_keys=True))


def sort_stats(root: Path) -> None:
    """``meta/stats.json`` with sorted keys: LeRobot builds its keys from a set, so their
    order (and the file's bytes) differed between two runs of the same computation."""
    path = Path(root) / "meta" / "stats.json"
    path.write_text(json.dumps(json.loads(path.read_text()), indent=4, sort_keys=True))


def load_dataset(root: Path, repo_id: str | None = None):
    """Stock ``LeRobotDataset`` for one of our dataset roots, offline."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    if not (root / "meta" / "info.json").is_file():
        raise FileNotFoundError(f"{root}: not a LeRobot dataset (no meta/info.json)")
    return LeRobotDataset(repo_id or f"wtl/{root.parent.name}", root=root)


def read_columns(root: Path, keys: Sequence[str]) -> dict[str, np.ndarray]:
    """Whole columns of a dataset as numpy arrays (fast path for training on state data)."""
    root = Path(root)
    files = sorted((root / "data").glob("chunk-*/file-*.parquet"))
    if not files:
        raise FileNotFoundError(f"{root}: no data parquet files")
    table = pa.concat_tables(pq.read_table(f, columns=list(keys)) for f in files)
    out = {}
    for key in keys:
        column = table.column(key).combine_chunks()
        out[key] = _to_numpy(column)
    return out


def episode_bounds(episode_index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each episode's first frame and length, from a dataset's ``episode_index`` column
    (episodes 0..n-1, stored in order, as every wtl dataset is)."""
    n = int(episode_index.max()) + 1
    starts = np.searchsorted(episode_index, np.arange(n))
    return starts, np.diff(np.append(starts, len(episode_index)))


def _to_numpy(column: pa.Array) -> np.ndarray:
    shape = []
    values = column
    while pa.types.is_fixed_size_list(values.type):
        shape.append(values.type.list_size)
        values = values.flatten()
    array = values.to_numpy(zero_copy_only=False)
    return array.reshape(len(column), *shape) if shape else array


def episode_writer(root: Path, repo_id: str, suite, features: dict, images: bool = False):
    """The writer for a suite's episodes: LeRobot's own (camera frames as video) when the
    episodes carry images, else our fast state-only writer."""
    if images:
        return StockDatasetWriter(
            root, repo_id, suite.fps, features, robot_type=suite.robot_type, videos=True
        )
    return StateDatasetWriter(root, repo_id, suite.fps, features, suite.robot_type)
