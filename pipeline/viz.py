"""Rerun recordings of our datasets: one episode, one meta-test task, the outcome matrix.

Entity paths follow lerobot-dataset-viz for the features both show (``action``, ``state``,
``next.reward``, ``next.done``, ``next.success``, camera keys; timelines ``frame_index`` and
``timestamp``), so a researcher sees the same names in either tool. We add ``scene`` (a
top-down sketch of the state when a dataset has no camera), ``episode`` (what the episode is,
as text) and a blueprint in every recording, so it opens laid out.

- ``episode_recording``: any episode of any of our datasets.
- ``task_recording``: for an evaluation-rollouts dataset, a task's demonstration, trial (pi_I)
  and re-trial (pi_II) side by side on one timeline, under ``demo/``, ``trial/``, ``retrial/``.
- ``matrix_recording``: the failure-analysis outcome matrix (Phase I outcome x Phase II
  outcome, paper Table 3) as a table whose counts link to ``cells/<phase I>__<phase II>``,
  where that cell's trial and re-trial episodes are; also as a tensor. Labels are the
  dataset's ``outcome`` column when it has one (named by its suite), else success / failure.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from pipeline.episode_bank import EpisodeBank, load_episode_bank
from pipeline.lineage import read_lineage
from pipeline.suites import get_suite

FALLBACK_LABELS = ("failure", "success")
SCALARS = ("next.reward", "next.done", "next.success")
EPISODE_COLUMNS = (
    "task_id",
    "method",
    "phase",
    "policy_seed",
    "snapshot_step",
    "outcome",
    "cond_episode_index",
    "trial_episode_index",
    "family",
    "task_type",
)


@dataclass
class DatasetView:
    """What a recording needs from a dataset root: its episodes (``EpisodeBank``, the one
    reader of our datasets) and its LeRobot info."""

    root: Path
    info: dict
    bank: EpisodeBank

    @classmethod
    def open(cls, root: Path) -> DatasetView:
        root = Path(root)
        info_path = root / "meta" / "info.json"
        if not info_path.is_file():
            raise FileNotFoundError(f"{root}: not a LeRobot dataset (no meta/info.json)")
        info = json.loads(info_path.read_text())
        extra = tuple(k for k in EPISODE_COLUMNS if k in info["features"])
        return cls(root, info, load_episode_bank(root, extra))

    @property
    def header(self) -> dict:
        return self.bank.header

    @cached_property
    def tasks(self) -> dict[int, object]:
        return {t.task_id: t for t in self.bank.tasks}

    @cached_property
    def suite(self):
        return get_suite(self.header["env_id"])

    @property
    def camera_keys(self) -> list[str]:
        return [k for k, f in self.info["features"].items() if f["dtype"] in ("video", "image")]

    @property
    def num_episodes(self) -> int:
        return self.bank.num_episodes

    def length(self, episode: int) -> int:
        if not 0 <= episode < self.num_episodes:
            raise ValueError(
                f"{self.root}: episode {episode} out of range 0..{self.num_episodes - 1}"
            )
        return int(self.bank.lengths[episode])

    def value(self, key: str, episode: int):
        return self.bank.columns[key][episode]

    def has(self, key: str) -> bool:
        return key in self.bank.columns

    def names(self, key: str) -> list[str] | None:
        return self.info["features"][key].get("names")

    def labels(self) -> tuple[str, ...]:
        if self.has("outcome") and self.suite.outcome_labels:
            return tuple(self.suite.outcome_labels)
        return FALLBACK_LABELS

    def label(self, episode: int) -> str:
        labels = self.labels()
        if labels is not FALLBACK_LABELS:
            return labels[int(self.value("outcome", episode))]
        return FALLBACK_LABELS[int(bool(self.bank.success[episode]))]

    def describe(self, episode: int) -> str:
        task = self.tasks.get(int(self.value("task_id", episode))) if self.has("task_id") else None
        lines = [f"**episode {episode}** of `{self.root}`"]
        if task is not None:
            lines += [
                f"task {task.task_id} ({task.split}): {task.description}",
                f"group: {self.suite.group_of(task.facts)}",
            ]
        lines.append(f"outcome: **{self.label(episode)}**")
        return "\n\n".join(lines)

    def steps(self, episode: int) -> dict[str, np.ndarray]:
        """One episode's per-step arrays: state, action and the scalar signals."""
        n, bank = self.length(episode), self.bank
        done = np.zeros(n, dtype=bool)
        done[-1] = True
        return {
            "observation.state": bank.states[episode, :n],
            "action": bank.actions[episode, :n],
            "next.reward": bank.rewards[episode, :n],
            "next.done": done,
            "next.success": bank.step_success[episode, :n],
        }


def _images(view: DatasetView, episode: int) -> dict[str, np.ndarray]:
    """Camera frames of one episode (decoded by stock LeRobot), as HWC uint8."""
    if not view.camera_keys:
        return {}
    from pipeline.lerobot_io import load_dataset

    dataset = load_dataset(view.root)
    frames: dict[str, list] = {k: [] for k in view.camera_keys}
    start = int(np.sum(view.bank.lengths[:episode]))
    for index in range(start, start + view.length(episode)):
        item = dataset[index]
        for key in view.camera_keys:
            frames[key].append((item[key].permute(1, 2, 0).numpy() * 255).astype(np.uint8))
    return {k: np.stack(v) for k, v in frames.items()}


def log_episode(rec, view: DatasetView, episode: int, prefix: str = "") -> None:
    """One episode's frames under ``prefix`` (lerobot-dataset-viz's entity names below it)."""
    import rerun as rr

    steps, path = view.steps(episode), (lambda name: f"{prefix}{name}")
    images = _images(view, episode)
    sketch = view.suite.scene_sketch(steps["observation.state"])
    rec.log(
        path("episode"),
        rr.TextDocument(view.describe(episode), media_type=rr.MediaType.MARKDOWN),
        static=True,
    )
    fps = view.info["fps"]
    for t in range(view.length(episode)):
        rec.set_time("frame_index", sequence=t)
        rec.set_time("timestamp", timestamp=t / fps)  # LeRobot's timestamp: frame_index / fps
        for key, frames in images.items():
            rec.log(path(key), rr.Image(frames[t]))
        rec.log(path("action"), rr.Scalars(steps["action"][t]))
        rec.log(path("state"), rr.Scalars(steps["observation.state"][t]))
        for key in SCALARS:
            rec.log(path(key), rr.Scalars(float(steps[key][t])))
        for name, points in sketch.items():
            rec.log(
                path(f"scene/{name}"),
                rr.Points2D(
                    points.xy[t], radii=points.radii, colors=points.colors, labels=points.labels
                ),
            )


def _episode_views(view: DatasetView, prefix: str, title: str):
    import rerun as rr
    import rerun.blueprint as rrb

    picture = [
        rrb.Spatial2DView(origin=f"{prefix}{k}", name=f"{title}: camera") for k in view.camera_keys
    ]
    if not picture:
        picture = [rrb.Spatial2DView(origin=f"{prefix}scene", name=f"{title}: scene (top-down)")]
    action = rrb.TimeSeriesView(
        origin=f"{prefix}action",
        name=f"{title}: action",
        overrides={f"{prefix}action": rr.SeriesLines(names=view.names("action"))},
    )
    signals = rrb.TimeSeriesView(
        origin=f"/{prefix}",
        contents=[f"/{prefix}{k}" for k in SCALARS],
        name=f"{title}: reward, done, success",
    )
    text = rrb.TextDocumentView(origin=f"{prefix}episode", name=f"{title}: episode")
    shares = [3] * len(picture) + [2, 2, 1]
    return rrb.Vertical(*picture, action, signals, text, row_shares=shares)


def episode_recording(view: DatasetView, episode: int, rec) -> None:
    import rerun as rr
    import rerun.blueprint as rrb

    log_episode(rec, view, episode)
    state = rrb.TimeSeriesView(
        origin="state",
        name="state",
        overrides={"state": rr.SeriesLines(names=view.names("observation.state"))},
    )
    rec.send_blueprint(rrb.Blueprint(rrb.Horizontal(_episode_views(view, "", "episode"), state)))


def _demos_view(view: DatasetView) -> DatasetView:
    lineage = read_lineage(view.root) or {}
    demos = lineage.get("inputs", {}).get("demos")
    if not demos:
        raise ValueError(
            f"{view.root}: its lineage names no demos input; is it an evaluation dataset?"
        )
    path = view.root.parent.parent / demos["stage"] / demos["version"]
    if not path.is_dir():
        raise FileNotFoundError(f"{view.root}: its demos input {path} is not on disk")
    return DatasetView.open(path)


def is_evaluation(view: DatasetView) -> bool:
    return view.header.get("kind") == "evaluation_rollouts"


def trial_pairs(view: DatasetView) -> list[tuple[int, int]]:
    """(trial episode, re-trial episode) pairs of WTL's meta-test episodes (the final
    checkpoints', not the learning curve's) in an evaluation dataset."""
    if not is_evaluation(view):
        raise ValueError(
            f"{view.root}: not an evaluation-rollouts dataset (kind {view.header.get('kind')!r})"
        )
    retrial = view.header["methods"].index("wtl")
    final = view.bank.columns["snapshot_step"] == -1 if view.has("snapshot_step") else None
    pairs = []
    for e in range(view.num_episodes):
        if int(view.value("method", e)) == retrial and (final is None or final[e]):
            pairs.append((int(view.value("trial_episode_index", e)), e))
    return pairs


def task_recording(view: DatasetView, task_id: int, rec, seed: int | None = None) -> None:
    import rerun as rr
    import rerun.blueprint as rrb

    pairs = [(t, r) for t, r in trial_pairs(view) if int(view.value("task_id", r)) == task_id]
    if seed is not None:
        pairs = [(t, r) for t, r in pairs if int(view.value("policy_seed", r)) == seed]
    if not pairs:
        known = sorted({int(view.value("task_id", r)) for _, r in trial_pairs(view)})
        raise ValueError(
            f"{view.root}: no WTL episodes of task {task_id}"
            f"{'' if seed is None else f' for policy seed {seed}'}; tasks: {known}"
        )
    trial, retrial = pairs[0]
    demos = _demos_view(view)
    log_episode(rec, demos, int(view.value("cond_episode_index", retrial)), "demo/")
    log_episode(rec, view, trial, "trial/")
    log_episode(rec, view, retrial, "retrial/")
    task = view.tasks[task_id]
    summary = (
        f"## task {task_id}: {task.description}\n\ngroup: {view.suite.group_of(task.facts)}; "
        f"policy seed {int(view.value('policy_seed', retrial))}\n\n"
        f"| phase | outcome |\n|---|---|\n| trial (pi_I) | {view.label(trial)} |\n"
        f"| re-trial (pi_II) | {view.label(retrial)} |"
    )
    rec.log("task", rr.TextDocument(summary, media_type=rr.MediaType.MARKDOWN), static=True)
    columns = [
        _episode_views(demos, "demo/", "demo"),
        _episode_views(view, "trial/", "trial"),
        _episode_views(view, "retrial/", "re-trial"),
    ]
    rec.send_blueprint(
        rrb.Blueprint(
            rrb.Vertical(
                rrb.TextDocumentView(origin="task", name="task"),
                rrb.Horizontal(*columns),
                row_shares=[1, 8],
            )
        )
    )


def outcome_matrix(
    view: DatasetView,
) -> tuple[tuple[str, ...], np.ndarray, dict[tuple[str, str], list]]:
    """Labels, counts[phase I, phase II] and the (trial, re-trial) pairs in each cell."""
    labels = view.labels()
    counts = np.zeros((len(labels), len(labels)), dtype=np.int64)
    cells: dict[tuple[str, str], list] = {}
    for trial, retrial in trial_pairs(view):
        a, b = view.label(trial), view.label(retrial)
        counts[labels.index(a), labels.index(b)] += 1
        cells.setdefault((a, b), []).append((trial, retrial))
    return labels, counts, cells


def cell_path(phase_one: str, phase_two: str) -> str:
    return f"cells/{phase_one}__{phase_two}"


def matrix_recording(view: DatasetView, rec, episodes_per_cell: int = 20) -> np.ndarray:
    """The outcome matrix, each cell linking to (up to ``episodes_per_cell``) of its episodes."""
    import rerun as rr
    import rerun.blueprint as rrb

    labels, counts, cells = outcome_matrix(view)
    header = "| Phase I \\ Phase II | " + " | ".join(labels) + " |"
    lines = [header, "|" + "---|" * (len(labels) + 1)]
    for i, a in enumerate(labels):
        row = [
            f"[{counts[i, j]}](recording://{cell_path(a, b)})" if counts[i, j] else "0"
            for j, b in enumerate(labels)
        ]
        lines.append(f"| **{a}** | " + " | ".join(row) + " |")
    table = (
        f"## WTL outcome matrix ({int(counts.sum())} trial / re-trial pairs)\n\n"
        + "\n".join(lines)
        + "\n\nClick a count to select that cell's episodes."
    )
    rec.log(
        "outcome_matrix/table",
        rr.TextDocument(table, media_type=rr.MediaType.MARKDOWN),
        static=True,
    )
    rec.log(
        "outcome_matrix/counts", rr.Tensor(counts, dim_names=["phase_I", "phase_II"]), static=True
    )
    tabs = []
    for (a, b), pairs in sorted(cells.items()):
        listing = [
            f"## Phase I {a}, Phase II {b}: {len(pairs)} pairs",
            "| task | group | seed |",
            "|---|---|---|",
        ]
        for _trial, retrial in pairs:
            task = view.tasks[int(view.value("task_id", retrial))]
            listing.append(
                f"| {task.task_id} | {view.suite.group_of(task.facts)} | "
                f"{int(view.value('policy_seed', retrial))} |"
            )
        rec.log(
            cell_path(a, b),
            rr.TextDocument("\n".join(listing), media_type=rr.MediaType.MARKDOWN),
            static=True,
        )
        for trial, retrial in pairs[:episodes_per_cell]:
            task_id, seed = (
                int(view.value("task_id", retrial)),
                int(view.value("policy_seed", retrial)),
            )
            base = f"{cell_path(a, b)}/task_{task_id}_seed_{seed}/"
            log_episode(rec, view, trial, base + "trial/")
            log_episode(rec, view, retrial, base + "retrial/")
        tabs.append(
            rrb.Horizontal(
                rrb.TextDocumentView(origin=cell_path(a, b), name="episodes"),
                rrb.Spatial2DView(origin=cell_path(a, b), name="scenes"),
                name=f"{a} -> {b}",
            )
        )
    overview = rrb.Vertical(
        rrb.TextDocumentView(origin="outcome_matrix/table", name="outcome matrix"),
        rrb.TensorView(origin="outcome_matrix/counts", name="counts"),
    )
    rec.send_blueprint(
        rrb.Blueprint(
            rrb.Horizontal(overview, rrb.Tabs(*tabs) if tabs else overview, column_shares=[1, 2])
        )
    )
    return counts


def write_summary_recording(view: DatasetView, rrd: Path) -> np.ndarray:
    """The outcome matrix of the evaluation dataset ``view``, saved to ``rrd``."""
    import rerun as rr

    root = view.root
    rec = rr.RecordingStream(f"wtl/{root.parent.name}", recording_id=f"summary-{root.name}")
    rec.save(rrd)
    counts = matrix_recording(view, rec)
    rec.flush()
    rec.disconnect()
    return counts
