"""The task table every episode dataset carries in ``meta/wtl_tasks.json``.

LeRobot's own task table maps a task string to an index; meta-learning needs more per task:
its split, the facts that define it, and which episodes belong to it. We keep those here
(LeRobot ignores the file) and as per-frame features, so either view works.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

TASKS_FILE = "wtl_tasks.json"
SPLITS = ("meta_train", "meta_val", "meta_test")
Split = Literal["meta_train", "meta_val", "meta_test"]  # SPLITS, as a params type


@dataclass
class TaskRecord:
    task_id: int
    split: str
    facts: dict[str, Any]
    description: str
    episodes: list[int] = field(default_factory=list)


def write_tasks(root: Path, env_id: str, tasks: list[TaskRecord], **extra: Any) -> None:
    path = Path(root) / "meta" / TASKS_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    body = {"env_id": env_id, **extra, "tasks": [asdict(t) for t in tasks]}
    path.write_text(json.dumps(body, indent=1) + "\n")


def read_tasks(root: Path) -> tuple[dict[str, Any], list[TaskRecord]]:
    path = Path(root) / "meta" / TASKS_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: missing; is {root} a wtl episode dataset?")
    body = json.loads(path.read_text())
    tasks = [TaskRecord(**t) for t in body.pop("tasks")]
    return body, tasks


def split_ranges(tasks: list[TaskRecord]) -> dict[str, str]:
    """LeRobot-style ``info.json`` splits ("start:end" episode ranges) per meta split.

    A range says every episode in it belongs to the split, so the writers write split by
    split; a split whose episodes are not one contiguous range is an error, not a range that
    would hand a reader another split's episodes.
    """
    out = {}
    total = sum(len(t.episodes) for t in tasks)
    out["train"] = f"0:{total}"
    for split in SPLITS:
        episodes = sorted(e for t in tasks if t.split == split for e in t.episodes)
        if not episodes:
            continue
        start, end = episodes[0], episodes[-1] + 1
        if end - start != len(episodes):
            raise ValueError(
                f"{split}: its {len(episodes)} episodes are not one range ({start}:{end} "
                "holds other splits' episodes); write the episodes split by split"
            )
        out[split] = f"{start}:{end}"
    return out
