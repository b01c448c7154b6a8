"""Dataset cards: every materialised dataset carries a README.md rendered from a template here.

A stage renders its card with ``render_card``, which also keeps what it said in
``meta/wtl_card.json``; ``wtl push`` re-renders the card from that for the repo it pushes to
(``rerender_card``), so the card on a hub names the repo it is in.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

DATA_FILES = ("dataset_card.md", "citations.bib")  # hashed into the code version of importers
TEMPLATE = Path(__file__).parent / DATA_FILES[0]
CITATIONS = Path(__file__).parent / DATA_FILES[1]
CARD_FILE = "README.md"
CARD_INPUTS = "meta/wtl_card.json"  # what the stage said of its dataset, for re-rendering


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
    """Write ``root/README.md``: hub front matter (license, robotics, LeRobot tags, configs,
    pretty name) and a body saying what the dataset is, how it was made, its features and
    splits, its limitations and how to cite it.

    ``splits`` rows: ``{"name", "episodes", "tasks"}`` and optionally ``"success"`` (a rate).
    """
    inputs = {
        "title": title,
        "description": description,
        "lineage": lineage,
        "feature_docs": feature_docs or {},
        "splits": splits or [],
        "summary": summary or {},
        "notes": notes,
        "tags": tags or [],
    }
    path = Path(root) / CARD_INPUTS
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(inputs, indent=2, sort_keys=True, default=str) + "\n")
    return _render(Path(root), Path(root) / CARD_FILE, repo_id, inputs)


def rerender_card(root: Path, repo_id: str, dest: Path) -> Path:
    """The card of the dataset at ``root`` as it reads in repo ``repo_id``, written to ``dest``."""
    path = Path(root) / CARD_INPUTS
    try:
        inputs = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ValueError(f"{path}: no card inputs to render the card from ({err})") from None
    return _render(Path(root), Path(dest), repo_id, inputs)


def _render(root: Path, dest: Path, repo_id: str, inputs: dict[str, Any]) -> Path:
    from huggingface_hub import DatasetCard, DatasetCardData

    info = json.loads((root / "meta" / "info.json").read_text())
    card_data = DatasetCardData(
        pretty_name=inputs["title"],
        license="apache-2.0",
        task_categories=["robotics"],
        tags=["LeRobot", "watch-try-learn", "simulation", *inputs["tags"]],
        configs=[{"config_name": "default", "data_files": "data/*/*.parquet"}],
    )
    rows = [dict(row) for row in inputs["splits"]]
    has_success = any("success" in row for row in rows)
    for row in rows:
        if "success" in row and isinstance(row["success"], float):
            row["success"] = f"{row['success']:.3f}"
    lineage = inputs["lineage"]
    card = DatasetCard.from_template(
        card_data,
        template_path=str(TEMPLATE),
        title=inputs["title"],
        description=inputs["description"],
        repo_id=repo_id,
        info=info,
        lineage=lineage,
        params_yaml=yaml.safe_dump(lineage.get("params", {}), sort_keys=True),
        # a '|' inside a markdown table cell ends the cell
        feature_docs={k: v.replace("|", "\\|") for k, v in inputs["feature_docs"].items()},
        splits=rows,
        has_success=has_success,
        summary=inputs["summary"],
        notes=inputs["notes"],
        citations=CITATIONS.read_text().strip(),
    )
    dest.parent.mkdir(parents=True, exist_ok=True)
    card.save(dest)
    return dest
