"""Dataset cards: every materialised dataset carries a README.md rendered from a template here."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

DATA_FILES = ("dataset_card.md",)  # hashed into the code version of what imports this
TEMPLATE = Path(__file__).parent / DATA_FILES[0]


def render_card(
    root: Path,
    *,
    repo_id: str,
    title: str,
    description: str,
    lineage: dict[str, Any],
    feature_docs: dict[str, str] | None = None,
    splits: list[dict[str, Any]] | None = None,
    summary: dict[str, Any] | None = None,
    notes: str = "",
    tags: list[str] | None = None,
) -> Path:
    """Write ``root/README.md``: hub front matter (license, robotics, LeRobot tags, configs)
    and a body saying what the dataset is, how it was made, its features and splits.

    ``splits`` rows: ``{"name", "episodes", "tasks"}`` and optionally ``"success"`` (a rate).
    """
    from huggingface_hub import DatasetCard, DatasetCardData

    info = json.loads((Path(root) / "meta" / "info.json").read_text())
    card_data = DatasetCardData(
        license="apache-2.0",
        task_categories=["robotics"],
        tags=["LeRobot", "watch-try-learn", *(tags or [])],
        configs=[{"config_name": "default", "data_files": "data/*/*.parquet"}],
    )
    rows = splits or []
    has_success = any("success" in row for row in rows)
    for row in rows:
        if "success" in row and isinstance(row["success"], float):
            row["success"] = f"{row['success']:.3f}"
    card = DatasetCard.from_template(
        card_data,
        template_path=str(TEMPLATE),
        title=title,
        description=description,
        repo_id=repo_id,
        info=info,
        lineage=lineage,
        params_yaml=yaml.safe_dump(lineage.get("params", {}), sort_keys=True),
        # a '|' inside a markdown table cell ends the cell
        feature_docs={k: v.replace("|", "\\|") for k, v in (feature_docs or {}).items()},
        splits=rows,
        has_success=has_success,
        summary=summary or {},
        notes=notes,
    )
    path = Path(root) / "README.md"
    card.save(path)
    return path
