"""A materialised dataset's files: is it complete, and what exactly is in it (digests).

Both are what push and pull rely on: a dataset that is not complete is never sent, and a
pulled one must match the remote's checksums file by file before it is placed.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from fnmatch import fnmatch
from pathlib import Path

# stored through git-lfs (the hub's own defaults cover these); the rest is small text
LFS_PATTERNS = ("*.parquet", "*.mp4", "*.png", "*.rrd", "*.safetensors", "*.arrow", "*.bin")
IGNORED = (".gitattributes",)


@dataclass(frozen=True)
class FileDigest:
    size: int
    sha256: str
    git_sha1: str  # the git blob id of the content (what the hub calls blob_id / oid)


def is_lfs(path: str) -> bool:
    name = path.rsplit("/", 1)[-1]
    return any(fnmatch(name, pattern) for pattern in LFS_PATTERNS)


def digest_file(path: Path) -> FileDigest:
    sha256, size = hashlib.sha256(), path.stat().st_size
    git = hashlib.sha1(f"blob {size}\0".encode())
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            sha256.update(block)
            git.update(block)
    return FileDigest(size, sha256.hexdigest(), git.hexdigest())


def manifest(root: Path) -> dict[str, FileDigest]:
    """Every file below ``root`` (posix relative paths), with its digests."""
    root = Path(root)
    files = {p.relative_to(root).as_posix(): p for p in root.rglob("*") if p.is_file()}
    return {
        name: digest_file(path)
        for name, path in sorted(files.items())
        if name not in IGNORED and ".git" not in name.split("/")
    }


def incomplete(root: Path) -> list[str]:
    """What is missing or inconsistent in the LeRobot v3.0 dataset at ``root`` (empty: complete)."""
    import pyarrow.parquet as pq

    root = Path(root)
    problems: list[str] = []
    info_path = root / "meta" / "info.json"
    if not info_path.is_file():
        return [f"{info_path}: missing (not a LeRobot dataset, or never finalized)"]
    info = json.loads(info_path.read_text())
    for name in ("meta/stats.json", "meta/tasks.parquet", "meta/wtl_lineage.json", "README.md"):
        if not (root / name).is_file():
            problems.append(f"{root / name}: missing")
    episode_files = sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))
    if not episode_files:
        return problems + [f"{root / 'meta/episodes'}: no episodes table (never finalized)"]
    episodes = pq.read_table(episode_files).to_pydict()
    if len(episodes["episode_index"]) != info["total_episodes"]:
        problems.append(
            f"{info_path}: total_episodes {info['total_episodes']}, episodes table has "
            f"{len(episodes['episode_index'])}"
        )
    if sum(episodes["length"]) != info["total_frames"]:
        problems.append(
            f"{info_path}: total_frames {info['total_frames']} != sum of episode lengths"
        )
    expected = {
        info["data_path"].format(chunk_index=c, file_index=f)
        for c, f in zip(episodes["data/chunk_index"], episodes["data/file_index"], strict=True)
    }
    for key, feature in info["features"].items():
        if feature["dtype"] == "video":
            chunks, files = (
                episodes[f"videos/{key}/chunk_index"],
                episodes[f"videos/{key}/file_index"],
            )
            expected |= {
                info["video_path"].format(video_key=key, chunk_index=c, file_index=f)
                for c, f in zip(chunks, files, strict=True)
            }
    problems += [
        f"{root / name}: missing" for name in sorted(expected) if not (root / name).is_file()
    ]
    return problems
