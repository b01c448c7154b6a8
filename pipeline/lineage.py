"""Where stage outputs live and how their lineage is recorded.

<out>/<stage>/<version>/                 a finished output (only ever created by a rename)
<out>/<stage>/.tmp-<version>-<pid>/      an output being written
...<version>/meta/wtl_lineage.json       lineage of a dataset (a dir LeRobot leaves alone)
...<version>/wtl_lineage.json            lineage of a checkpoint or a results folder
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

LINEAGE_FILE = "wtl_lineage.json"
TMP_PREFIX = ".tmp-"


def lineage_path(output_root: Path, kind: str) -> Path:
    return output_root / "meta" / LINEAGE_FILE if kind == "dataset" else output_root / LINEAGE_FILE


def write_lineage(output_root: Path, kind: str, lineage: dict[str, Any]) -> None:
    path = lineage_path(output_root, kind)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(lineage, indent=2, sort_keys=True, default=str) + "\n")


def read_lineage(output_root: Path) -> dict[str, Any] | None:
    for kind in ("dataset", "checkpoint"):
        path = lineage_path(output_root, kind)
        if path.is_file():
            return json.loads(path.read_text())
    return None


def stage_dir(out: Path, stage: str) -> Path:
    return out / stage


def version_dir(out: Path, stage: str, version: str) -> Path:
    return out / stage / version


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


def temp_dir(out: Path, stage: str, version: str) -> Path:
    return out / stage / f"{TMP_PREFIX}{version}-{os.getpid()}"


def abandoned_temp_dirs(out: Path) -> list[Path]:
    """Temp dirs whose writing process is gone (killed, crashed)."""
    found = []
    if not out.is_dir():
        return found
    for stage_root in out.iterdir():
        if not stage_root.is_dir():
            continue
        for child in stage_root.iterdir():
            if child.name.startswith(TMP_PREFIX) and not _pid_alive(child.name.rsplit("-", 1)[-1]):
                found.append(child)
    return found


def _pid_alive(pid_text: str) -> bool:
    try:
        pid = int(pid_text)
    except ValueError:
        return False
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
