"""The fast state-dataset writer produces what LeRobot's own writer produces."""

import os

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import torch

from pipeline.episode_stats import episode_stats
from pipeline.lerobot_io import (
    VIDEO_FILE_MB,
    StateDatasetWriter,
    StockDatasetWriter,
    load_dataset,
    merge_datasets,
    read_columns,
)

FEATURES = {
    "observation.state": {"dtype": "float32", "shape": (6,), "names": None},
    "action": {"dtype": "float32", "shape": (2,), "names": None},
    "next.reward": {"dtype": "float32", "shape": (1,), "names": None},
    "next.done": {"dtype": "bool", "shape": (1,), "names": None},
    "flags": {"dtype": "bool", "shape": (2,), "names": None},
    "task_id": {"dtype": "int64", "shape": (1,), "names": None},
}


def _episodes(n=12, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for e in range(n):
        length = int(rng.integers(5, 30))
        frames = {
            "observation.state": rng.standard_normal((length, 6)).astype(np.float32),
            "action": rng.uniform(-1, 1, (length, 2)).astype(np.float32),
            "next.reward": rng.standard_normal((length, 1)).astype(np.float32),
            "next.done": (np.arange(length) == length - 1)[:, None],
            "flags": rng.random((length, 2)) < 0.5,
            "task_id": np.full((length, 1), e // 3, dtype=np.int64),
        }
        out.append((frames, f"task {e // 3}"))
    return out


def _write(cls, root, episodes):
    writer = cls(root, "test/ds", 20, FEATURES)
    for frames, task in episodes:
        writer.add_episode(frames, task)
    writer.finalize()
    return load_dataset(root, "test/ds")


def _assert_same_items_and_stats(dataset, reference) -> None:
    assert len(dataset) == len(reference)
    for i in range(len(reference)):
        a, b = dataset[i], reference[i]
        assert a.keys() == b.keys()
        for key in b:
            if isinstance(b[key], torch.Tensor):
                assert torch.equal(a[key], b[key]), (i, key)
            else:
                assert a[key] == b[key], (i, key)
    for key, stats in reference.meta.stats.items():
        for name, value in stats.items():
            np.testing.assert_allclose(
                dataset.meta.stats[key][name], value, rtol=1e-6, atol=1e-7, err_msg=key
            )


def test_fast_writer_matches_stock_writer_item_by_item(tmp_path):
    episodes = _episodes()
    fast = _write(StateDatasetWriter, tmp_path / "fast", episodes)
    stock = _write(StockDatasetWriter, tmp_path / "stock", episodes)
    assert fast.num_episodes == stock.num_episodes == 12
    _assert_same_items_and_stats(fast, stock)
    assert fast.meta.tasks.equals(stock.meta.tasks)
    fast_eps, stock_eps = fast.meta.episodes.to_pandas(), stock.meta.episodes.to_pandas()
    assert list(fast_eps.columns) == list(stock_eps.columns)
    for column in stock_eps.columns:
        assert fast_eps[column].equals(stock_eps[column]), column


def test_the_episodes_table_is_the_bytes_lerobots_buffered_writer_makes(tmp_path):
    """Written in one go, column by column; LeRobot writes the same rows episode by episode
    through ``_save_episode_metadata`` (as the fast writer did before): the same file."""
    import pyarrow.parquet as pq

    from pipeline.lerobot_io import _lerobot

    _write(StateDatasetWriter, tmp_path / "fast", _episodes())
    ours = tmp_path / "fast" / "meta" / "episodes" / "chunk-000" / "file-000.parquet"
    rows = pq.read_table(ours).to_pylist()
    meta = _lerobot()["Metadata"].create(
        repo_id="test/ds",
        fps=20,
        features=FEATURES,
        root=tmp_path / "lerobot",
        use_videos=False,
        metadata_buffer_size=1_000_000,
    )
    for row in rows:
        stats = {k: np.asarray(v) for k, v in row.items() if k.startswith("stats/")}
        plain = {k: v for k, v in row.items() if not k.startswith(("stats/", "meta/"))}
        meta._save_episode_metadata({**plain, **stats})
    meta.finalize()
    theirs = tmp_path / "lerobot" / "meta" / "episodes" / "chunk-000" / "file-000.parquet"
    assert len(rows) == 12 and any(isinstance(v, list) for v in rows[0].values())
    assert ours.read_bytes() == theirs.read_bytes()


def test_fast_dataset_iterates_in_a_dataloader(tmp_path):
    dataset = _write(StateDatasetWriter, tmp_path / "fast", _episodes(4))
    batch = next(iter(torch.utils.data.DataLoader(dataset, batch_size=8, shuffle=True)))
    assert batch["observation.state"].shape == (8, 6) and batch["flags"].dtype == torch.bool


def test_read_columns_gives_whole_arrays(tmp_path):
    episodes = _episodes(3)
    _write(StateDatasetWriter, tmp_path / "fast", episodes)
    columns = read_columns(tmp_path / "fast", ["observation.state", "flags", "episode_index"])
    expected = np.concatenate([f["observation.state"] for f, _ in episodes])
    np.testing.assert_array_equal(columns["observation.state"], expected)
    assert columns["flags"].shape == (len(expected), 2)


def test_episode_stats_equal_lerobots_exactly():
    from lerobot.datasets.compute_stats import compute_episode_stats

    rng = np.random.default_rng(1)
    for _ in range(30):
        length = int(rng.integers(2, 60))
        columns = {
            "a": (rng.standard_normal((length, 4)) * rng.uniform(1e-3, 1e3)).astype(np.float32),
            "const": np.full(length, 3.5, np.float32),
            "ints": rng.integers(0, 5, length).astype(np.int64),
            "bools": rng.random(length) < 0.3,
            "f64": np.arange(length) / 20.0,
        }
        features = {
            k: {"dtype": str(v.dtype), "shape": v.shape[1:] or (1,)} for k, v in columns.items()
        }
        ours, theirs = episode_stats(columns, features), compute_episode_stats(columns, features)
        for key in theirs:
            for name in theirs[key]:
                assert ours[key][name].shape == theirs[key][name].shape
                np.testing.assert_array_equal(ours[key][name], theirs[key][name])


def test_bad_episode_is_rejected_with_the_key(tmp_path):
    writer = StateDatasetWriter(tmp_path / "bad", "test/ds", 20, FEATURES)
    frames, task = _episodes(1)[0]
    wrong = {**frames, "action": frames["action"].astype(np.float64)}
    with pytest.raises(ValueError, match="action: dtype float64"):
        writer.add_episode(wrong, task)
    missing = {k: v for k, v in frames.items() if k != "flags"}
    with pytest.raises(ValueError, match="missing \\['flags'\\]"):
        writer.add_episode(missing, task)


def _camera_episodes(n: int, size: int = 32, seed: int = 2) -> tuple[dict, list]:
    """Features with a video camera, and ``n`` episodes of noise frames for it."""
    features = {
        **FEATURES,
        "observation.images.cam": {
            "dtype": "video",
            "shape": (size, size, 3),
            "names": ["height", "width", "channels"],
        },
    }
    rng = np.random.default_rng(seed)
    episodes = [
        (
            {
                **frames,
                "observation.images.cam": rng.integers(
                    0, 256, (len(frames["action"]), size, size, 3), dtype=np.uint8
                ),
            },
            task,
        )
        for frames, task in _episodes(n=n)
    ]
    return features, episodes


def test_merged_pieces_are_the_dataset_one_writer_makes(tmp_path):
    """Camera demos recorded in pieces: LeRobot's aggregation joins the pieces, and the
    result is, item by item and stat by stat, the dataset one writer makes of all the
    episodes (the renumbered bookkeeping columns' stats included: lerobot#3508)."""
    features, episodes = _camera_episodes(4, size=64, seed=1)

    def write(root, part):
        writer = StockDatasetWriter(root, "test/ds", 20, features, videos=True)
        for frames, task in part:
            writer.add_episode(frames, task)
        writer.finalize()
        return root

    scheduling = os.sched_getscheduler(0)
    whole = load_dataset(write(tmp_path / "whole", episodes), "test/ds")
    # the AV1 encoder made this thread real-time (SCHED_FIFO 99) when run as root, as CI
    # is, and everything started from it would inherit that: the writer puts it back
    assert os.sched_getscheduler(0) == scheduling
    pieces = [
        write(tmp_path / f"piece{i}", part) for i, part in enumerate((episodes[:2], episodes[2:]))
    ]
    splits = {"train": "0:4", "meta_train": "0:3", "meta_test": "3:4"}
    merge_datasets(pieces, tmp_path / "merged", "test/ds", splits)
    merged = load_dataset(tmp_path / "merged", "test/ds")
    assert merged.meta.info["splits"] == splits
    _assert_same_items_and_stats(merged, whole)
    assert merged.meta.stats["index"]["max"] == [len(whole) - 1]
    a, b = merged.meta.episodes.to_pandas(), whole.meta.episodes.to_pandas()
    for column in (c for c in b.columns if c.startswith("stats/") and "images" not in c):
        np.testing.assert_allclose(
            np.stack(a[column]), np.stack(b[column]), rtol=1e-6, err_msg=column
        )
    table = pq.read_table(next((tmp_path / "merged" / "data").rglob("*.parquet")))
    assert pa.types.is_fixed_size_list(table.schema.field("observation.state").type)


def test_a_video_goes_on_in_a_new_file_at_the_size_limit(tmp_path):
    """A camera's video starts a new file at ``VIDEO_FILE_MB`` (LeRobot remuxes the whole
    open file to append an episode, so the limit bounds an append's cost). Stock LeRobot
    reads the same items from a file per episode as from one file, merged pieces too."""
    features, episodes = _camera_episodes(4, size=64, seed=1)

    def write(root, part, limit_mb):
        writer = StockDatasetWriter(
            root, "test/ds", 20, features, videos=True, video_files_size_in_mb=limit_mb
        )
        for frames, task in part:
            writer.add_episode(frames, task)
        writer.finalize()
        return root

    def videos(root):
        return sorted((root / "videos").rglob("*.mp4"))

    one = write(tmp_path / "one", episodes, 1000)
    many = write(tmp_path / "many", episodes, 0.001)  # each episode over the limit
    assert len(videos(one)) == 1 and len(videos(many)) == len(episodes)
    reference = load_dataset(one, "test/ds")
    _assert_same_items_and_stats(load_dataset(many, "test/ds"), reference)
    pieces = [
        write(tmp_path / f"piece{i}", part, 0.001)
        for i, part in enumerate((episodes[:2], episodes[2:]))
    ]
    merge_datasets(pieces, tmp_path / "merged", "test/ds", {"train": "0:4"})
    assert len(videos(tmp_path / "merged")) == len(episodes)
    _assert_same_items_and_stats(load_dataset(tmp_path / "merged", "test/ds"), reference)
    default = StockDatasetWriter(tmp_path / "default", "test/ds", 20, features, videos=True)
    assert default.dataset.meta.video_files_size_in_mb == VIDEO_FILE_MB


def test_streamed_video_is_the_video_of_the_png_path(tmp_path):
    """Frames go to the encoder as they come (no PNG per frame): the same video bytes, so
    the same decoded frames, as LeRobot's default two-pass path."""
    features, episodes = _camera_episodes(3)
    roots = {}
    for name, extra in (("streamed", {}), ("png", {"streaming_encoding": False})):
        writer = StockDatasetWriter(tmp_path / name, "test/ds", 20, features, True, **extra)
        # LeRobot keeps no public flag for the mode; its writer holds the streaming encoder
        assert (writer.dataset.writer._streaming_encoder is not None) == (name == "streamed")
        for frames, task in episodes:
            writer.add_episode(frames, task)
        writer.finalize()
        roots[name] = tmp_path / name
    videos = {name: sorted((root / "videos").rglob("*.mp4")) for name, root in roots.items()}
    assert len(videos["streamed"]) == len(videos["png"]) == 1
    assert videos["streamed"][0].read_bytes() == videos["png"][0].read_bytes()
    streamed = load_dataset(roots["streamed"], "test/ds")
    assert len(streamed) == sum(len(frames["action"]) for frames, _ in episodes)


def test_an_episode_longer_than_the_encoder_queue_is_refused(tmp_path):
    features, episodes = _camera_episodes(1)
    frames, task = episodes[0]
    short = len(frames["action"]) - 1
    writer = StockDatasetWriter(
        tmp_path / "ds", "test/ds", 20, features, True, encoder_queue_maxsize=short
    )
    with pytest.raises(ValueError, match=f"{len(frames['action'])} frames .* \\({short} frames"):
        writer.add_episode(frames, task)
