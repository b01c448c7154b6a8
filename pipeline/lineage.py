"""Where stage outputs live and how their lineage is recorded.

<out>/<stage>/<version>/                     a finished output (only ever created by a rename)
<out>/<stage>/.tmp-<version>-<host>-<pid>/   an output being written
<out>/<stage>/.tmp-old-<version>-<...>/      a replaced output on its way out (``--force``)
<out>/<stage>/.lock-<version>                the lock a run holds while it makes a version
...<version>/meta/wtl_lineage.json           lineage of a dataset (a dir LeRobot leaves alone)
...<version>/wtl_lineage.json                lineage of a checkpoint or a results folder
...                        wtl_run.json      beside it: when and how long (not content)

The lineage file is the same for the same computation: what the output is, what it was
computed from, and its content manifest (sha256 of every other file but the card), which a
pull checks.
The time of the run is kept apart, so two runs of one version have identical content.
"""

from __future__ import annotations

import json
import os
import re
import socket
from pathlib import Path
from typing import Any

from data_cards import CARD_FILE  # presentation, not content: a push re-renders it
from pipeline.dataset_files import digest_file
from pipeline.locks import held_elsewhere

LINEAGE_FILE = "wtl_lineage.json"
RUN_FILE = "wtl_run.json"

TMP_PREFIX = ".tmp-"
LOCK_PREFIX = ".lock-"
VERSION = re.compile(r"[0-9a-f]{12}")


def lineage_path(output_root: Path, kind: str) -> Path:
    return output_root / "meta" / LINEAGE_FILE if kind == "dataset" else output_root / LINEAGE_FILE


def content_manifest(output_root: Path) -> dict[str, str]:
    """sha256 of every file below ``output_root`` but the lineage, run and card files."""
    root = Path(output_root)
    return {
        path.relative_to(root).as_posix(): digest_file(path).sha256
        for path in sorted(root.rglob("*"))
        if path.is_file()
        and path.name not in (LINEAGE_FILE, RUN_FILE)
        and path.relative_to(root).as_posix() != CARD_FILE
    }


def write_lineage(
    output_root: Path, kind: str, lineage: dict[str, Any], run: dict[str, Any] | None = None
) -> None:
    """The lineage (with the output's content manifest) and, apart, the run's times."""
    path = lineage_path(output_root, kind)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = {**lineage, "manifest": content_manifest(output_root)}
    path.write_text(json.dumps(body, indent=2, sort_keys=True, default=str) + "\n")
    if run is not None:
        (path.parent / RUN_FILE).write_text(json.dumps(run, indent=2, sort_keys=True) + "\n")


def read_lineage(output_root: Path) -> dict[str, Any] | None:
    """The output's lineage, with its run's times (``created_at``, ``duration_s``) merged in."""
    for kind in ("dataset", "checkpoint"):
        path = lineage_path(output_root, kind)
        if path.is_file():
            lineage = json.loads(path.read_text())
            run = path.parent / RUN_FILE
            return {**(json.loads(run.read_text()) if run.is_file() else {}), **lineage}
    return None


def stage_dir(out: Path, stage: str) -> Path:
    return out / stage


def version_dir(out: Path, stage: str, version: str) -> Path:
    return out / stage / version


def lock_path(out: Path, stage: str, version: str) -> Path:
    return out / stage / f"{LOCK_PREFIX}{version}"


def is_complete(path: Path) -> bool:
    """A finished output: a version dir (never a temp dir) holding its lineage."""
    return path.is_dir() and not path.name.startswith(TMP_PREFIX) and read_lineage(path) is not None


def complete_versions(out: Path, stage: str) -> list[tuple[Path, dict[str, Any]]]:
    """Finished outputs of ``stage``, newest first."""
    root = stage_dir(out, stage)
    if not root.is_dir():
        return []
    found = []
    for child in root.iterdir():
        if is_complete(child):
            found.append((child, read_lineage(child)))
    return sorted(found, key=lambda item: item[1].get("created_at", ""), reverse=True)


def _owner() -> str:
    """This process, as temp dir names carry it (host and pid)."""
    return f"{socket.gethostname()}-{os.getpid()}"


def temp_dir(out: Path, stage: str, version: str) -> Path:
    return out / stage / f"{TMP_PREFIX}{version}-{_owner()}"


def temp_dirs_of(out: Path, stage: str, version: str) -> list[Path]:
    """Every temp dir of ``version`` (this process's and dead tries', e.g. a killed worker's
    that a retry follows: whoever holds the version's lock may remove them all)."""
    root = stage_dir(out, stage)
    return sorted(root.glob(f"{TMP_PREFIX}{version}-*")) if root.is_dir() else []


def aside_dir(out: Path, stage: str, version: str) -> Path:
    """Where a finished output goes while a forced re-run's output takes its place."""
    return out / stage / f"{TMP_PREFIX}old-{version}-{_owner()}"


def pull_dir(out: Path) -> tuple[Path, Path]:
    """A pull's staging dir and the lock it holds while it pulls."""
    return out / f"{TMP_PREFIX}pull-{_owner()}", out / f"{LOCK_PREFIX}pull-{_owner()}"


def push_dir(out: Path) -> tuple[Path, Path]:
    """A push's staging dir (the dataset as it goes out) and the lock it holds meanwhile."""
    return out / f"{TMP_PREFIX}push-{_owner()}", out / f"{LOCK_PREFIX}push-{_owner()}"


def _lock_of(leftover: Path) -> Path | None:
    """The lock whose holder may still be writing ``leftover`` (a ``.tmp-*`` dir)."""
    name = leftover.name[len(TMP_PREFIX) :]
    if name.startswith(("pull-", "push-")):
        return leftover.parent / (LOCK_PREFIX + name)
    version = name.removeprefix("old-")[:12]
    return leftover.parent / f"{LOCK_PREFIX}{version}" if VERSION.fullmatch(version) else None


def abandoned_temp_dirs(out: Path) -> list[Path]:
    """Temp dirs nobody is writing: their stage version's lock (or their pull's) is free.
    A lock, unlike a pid, also tells a live writer on another host sharing ``out``."""
    found = []
    if not out.is_dir():
        return found
    staging = (f"{TMP_PREFIX}pull-", f"{TMP_PREFIX}push-")
    candidates = [p for p in out.iterdir() if p.name.startswith(staging)]
    for stage_root in out.iterdir():
        if stage_root.is_dir() and not stage_root.name.startswith("."):
            candidates += [p for p in stage_root.iterdir() if p.name.startswith(TMP_PREFIX)]
    for leftover in candidates:
        lock = _lock_of(leftover)
        if leftover.is_dir() and (lock is None or not held_elsewhere(lock)):
            found.append(leftover)
    return found
