"""Rerun recordings of our datasets: one episode, one meta-test task, the outcome matrix.

Entity paths follow lerobot-dataset-viz for the features both show (``action``, ``state``,
``next.reward``, ``next.done``, ``next.success``, camera keys; timelines ``frame_index`` and
``timestamp``, here seconds from the episode's start), so a researcher sees the same names in
either tool. We add ``scene`` (a top-down sketch of the state when a dataset has no camera),
``scene_3d`` (for suites with a MuJoCo scene in ``pipeline.scene_3d``: every body posed from the
stored state, drawn with the scene's geometry), ``episode`` (what the episode is, as text) and
a blueprint in every recording, so it opens laid out.

- ``episode_recording``: any episode of any of our datasets.
- ``task_recording``: for an evaluation-rollouts dataset, a task's demonstration, trial (pi_I)
  and re-trial (pi_II) side by side on one timeline, under ``demo/``, ``trial/``, ``retrial/``.
- ``matrix_recording``: the failure-analysis outcome matrix (Phase I outcome x Phase II
  outcome, paper Table 3) as a labelled table whose counts link to
  ``cells/<phase I>__<phase II>``, and as a labelled grid; each cell's tab shows its task list
  and a grid of its trial / re-trial pairs, one small view per episode. Labels are the
  dataset's ``outcome`` column when it has one (named by its suite), else success / failure.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from pipeline.episode_bank import KEYPOINTS, EpisodeBank, load_episode_bank
from pipeline.lineage import read_lineage
from pipeline.scene_3d import SCENES, log_geometry, scene_for, send_compact, send_poses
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
    "repeat_index",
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

    def task(self, episode: int):
        """The episode's task record, or None for a dataset without task ids."""
        return self.tasks.get(int(self.value("task_id", episode))) if self.has("task_id") else None

    @property
    def has_scene_3d(self) -> bool:
        return self.suite.name in SCENES

    def describe(self, episode: int) -> str:
        task = self.task(episode)
        lines = [f"**episode {episode}** of `{self.root}`"]
        if task is not None:
            lines += [
                f"task {task.task_id} ({task.split}): {task.description}",
                f"group: {self.suite.group_of(task.facts)}",
            ]
        lines.append(f"outcome: **{self.label(episode)}**")
        return "\n\n".join(lines)

    def steps(self, episode: int) -> dict[str, np.ndarray]:
        """One episode's per-step arrays: state, action, the scalar signals, and the
        keypoints where the dataset has them (the bank holds them after the state)."""
        n, bank = self.length(episode), self.bank
        done = np.zeros(n, dtype=bool)
        done[-1] = True
        width = self.info["features"]["observation.state"]["shape"][0]
        steps = {
            "observation.state": bank.states[episode, :n, :width],
            "action": bank.actions[episode, :n],
            "next.reward": bank.rewards[episode, :n],
            "next.done": done,
            "next.success": bank.step_success[episode, :n],
        }
        if KEYPOINTS in self.info["features"]:
            steps[KEYPOINTS] = bank.states[episode, :n, width:]
        return steps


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


def log_episode(
    rec, view: DatasetView, episode: int, prefix: str = "", pictures_only: bool = False
) -> None:
    """One episode under ``prefix`` (lerobot-dataset-viz's entity names below it), each
    entity's steps sent as columns at once (``send_columns``, not a log call per step).
    ``pictures_only``: what a matrix cell's player shows (the 3-D scene where there is one,
    else the camera frames and the sketch), without the plots and text."""
    import rerun as rr

    steps, path = view.steps(episode), (lambda name: f"{prefix}{name}")
    n, fps = view.length(episode), view.info["fps"]
    frames = np.arange(n)
    # LeRobot's timestamp (frame_index / fps): a duration from the episode's start, not a
    # date (a `timestamp=` time would read as 1970-01-01)
    indexes = [
        rr.TimeColumn("frame_index", sequence=frames),
        rr.TimeColumn("timestamp", duration=frames / fps),
    ]

    def send(name: str, columns) -> None:
        rec.send_columns(path(name), indexes=indexes, columns=columns)

    task = view.task(episode)
    scene = scene_for(view.suite.name, task.facts, steps["observation.state"]) if task else None
    if scene is not None and pictures_only:
        # a player shows the first picture (_scene_views): here the 3-D scene, compact
        send_compact(rec, scene, indexes, prefix)
        return
    if scene is not None:
        log_geometry(rec, scene, prefix)
        send_poses(rec, scene, indexes, prefix)
    for key, images in _images(view, episode).items():
        height, width, _ = images.shape[1:]
        rec.log(
            path(key),
            rr.Image.from_fields(
                format=rr.components.ImageFormat(
                    width=width, height=height, color_model="RGB", channel_datatype="U8"
                )
            ),
            static=True,
        )
        send(key, rr.Image.columns(buffer=images.reshape(n, -1)))
    for name, points in view.suite.scene_sketch(steps["observation.state"]).items():
        rec.log(
            path(f"scene/{name}"),
            rr.Points2D.from_fields(radii=points.radii, colors=points.colors, labels=points.labels),
            static=True,
        )
        per_step = points.xy.shape[1]
        send(
            f"scene/{name}",
            rr.Points2D.columns(positions=points.xy.reshape(-1, 2)).partition([per_step] * n),
        )
    if pictures_only:
        return
    rec.log(
        path("episode"),
        rr.TextDocument(view.describe(episode), media_type=rr.MediaType.MARKDOWN),
        static=True,
    )
    send("action", rr.Scalars.columns(scalars=steps["action"]))
    send("state", rr.Scalars.columns(scalars=steps["observation.state"]))
    if KEYPOINTS in steps:
        send("keypoints", rr.Scalars.columns(scalars=steps[KEYPOINTS]))
    for key in SCALARS:
        send(key, rr.Scalars.columns(scalars=steps[key].astype(np.float64)))


# the 3-D views look at the table as the gripper suite's scene camera does (its MJCF)
EYE = {"position": (0.0, -0.78, 0.62), "look_target": (0.0, 0.0, 0.0), "eye_up": (0.0, 0.0, 1.0)}


def _scene_views(view: DatasetView, prefix: str, title: str) -> list:
    """The episode's pictures: the 3-D scene where the suite has one, then the camera frames
    (vision datasets) or else the top-down sketch."""
    import rerun.blueprint as rrb

    views = []
    if view.has_scene_3d:
        views.append(
            rrb.Spatial3DView(
                origin=f"{prefix}scene_3d",
                name=f"{title}: scene (3-D)",
                eye_controls=rrb.EyeControls3D(**EYE),
                line_grid=False,
            )
        )
    cameras = [
        rrb.Spatial2DView(origin=f"{prefix}{k}", name=f"{title}: camera") for k in view.camera_keys
    ]
    return views + (
        cameras or [rrb.Spatial2DView(origin=f"{prefix}scene", name=f"{title}: scene (top-down)")]
    )


def _episode_views(view: DatasetView, prefix: str, title: str):
    import rerun as rr
    import rerun.blueprint as rrb

    picture = _scene_views(view, prefix, title)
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
    text = rrb.TextDocumentView(
        origin=f"{prefix}episode", contents="$origin", name=f"{title}: episode"
    )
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


def repeat_of(view: DatasetView, episode: int) -> int:
    """Which run of Algorithm 2 on its task and seed an evaluation episode is (datasets from
    before ``repeats``: 0)."""
    return int(view.value("repeat_index", episode)) if view.has("repeat_index") else 0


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
        f"policy seed {int(view.value('policy_seed', retrial))}, "
        f"repeat {repeat_of(view, retrial)}\n\n"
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
                rrb.TextDocumentView(origin="task", contents="$origin", name="task"),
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


def outcome_matrix_per_group(
    view: DatasetView, labels: tuple[str, ...], cells: dict[tuple[str, str], list]
) -> dict[str, list[list[int]]]:
    """``outcome_matrix``'s counts per task group (``suite.group_of``: the gripper's
    families): which kind of task a trial's or a re-trial's failures come from."""
    tasks, group_of = view.tasks, view.suite.group_of
    per_group: dict[str, np.ndarray] = {}
    for (a, b), pairs in cells.items():
        for trial, _ in pairs:
            group = group_of(tasks[int(view.value("task_id", trial))].facts)
            counts = per_group.setdefault(group, np.zeros((len(labels),) * 2, dtype=np.int64))
            counts[labels.index(a), labels.index(b)] += 1
    return {group: per_group[group].tolist() for group in sorted(per_group)}


def cell_path(phase_one: str, phase_two: str) -> str:
    return f"cells/{phase_one}__{phase_two}"


def _matrix_table(labels: tuple[str, ...], counts: np.ndarray) -> str:
    header = "| trial (Phase I) \\ re-trial (Phase II) | " + " | ".join(labels) + " |"
    lines = [header, "|" + "---|" * (len(labels) + 1)]
    for i, a in enumerate(labels):
        row = [
            f"[{counts[i, j]}](recording://{cell_path(a, b)})" if counts[i, j] else "0"
            for j, b in enumerate(labels)
        ]
        lines.append(f"| **{a}** | " + " | ".join(row) + " |")
    return (
        f"## WTL outcome matrix ({int(counts.sum())} trial / re-trial pairs)\n\n"
        + "\n".join(lines)
        + "\n\nRows: the trial's outcome; columns: the re-trial's. Click a count to select "
        "that cell's episodes; each cell's tab on the right plays them."
    )


def _log_matrix_grid(rec, labels: tuple[str, ...], counts: np.ndarray) -> None:
    """The counts as a labelled grid (rows: Phase I, columns: Phase II), darker = more."""
    import rerun as rr

    n, size = len(labels), 100.0
    centers, labels_in, colors = [], [], []
    peak = max(int(counts.max()), 1)
    for i in range(n):
        for j in range(n):
            centers.append(((j + 0.5) * size, (i + 0.5) * size))
            labels_in.append(f"{counts[i, j]}")
            shade = int(235 - 175 * counts[i, j] / peak)
            colors.append((shade, shade, 255))
    rec.log(
        "outcome_matrix/grid/cells",
        rr.Boxes2D(
            centers=centers,
            half_sizes=[(size / 2 - 2, size / 2 - 2)] * (n * n),
            labels=labels_in,
            colors=colors,
            show_labels=True,
        ),
        static=True,
    )
    # row headers left of the grid; column headers above it, every other one higher, so
    # labels wider than a cell do not overlap
    headers = [(-size / 2, (i + 0.5) * size) for i in range(n)]
    headers += [((j + 0.5) * size, -size * (0.2 + 0.3 * (j % 2))) for j in range(n)]
    headers += [(-size / 2, -size * 0.5)]
    rec.log(
        "outcome_matrix/grid/headers",
        rr.Points2D(
            headers,
            radii=0.5,
            labels=[*labels, *labels, "trial \\ re-trial"],
            show_labels=True,
        ),
        static=True,
    )


def _cell_listing(view: DatasetView, a: str, b: str, pairs: list, shown: int) -> str:
    listing = [
        f"## trial {a}, re-trial {b}: {len(pairs)} pairs"
        + (f" (the first {shown} shown)" if shown < len(pairs) else ""),
        "| task | group | seed | repeat |",
        "|---|---|---|---|",
    ]
    for _trial, retrial in pairs:
        task = view.tasks[int(view.value("task_id", retrial))]
        listing.append(
            f"| {task.task_id} | {view.suite.group_of(task.facts)} | "
            f"{int(view.value('policy_seed', retrial))} | {repeat_of(view, retrial)} |"
        )
    return "\n".join(listing)


def matrix_recording(view: DatasetView, rec, episodes_per_cell: int = 8) -> np.ndarray:
    """The outcome matrix; each cell's tab lists its pairs and plays (up to
    ``episodes_per_cell``) of them, one small view per episode."""
    import rerun as rr
    import rerun.blueprint as rrb

    labels, counts, cells = outcome_matrix(view)
    rec.log(
        "outcome_matrix/table",
        rr.TextDocument(_matrix_table(labels, counts), media_type=rr.MediaType.MARKDOWN),
        static=True,
    )
    # the counts as data, for scripts (the layout shows the table and the grid)
    rec.log(
        "outcome_matrix/counts", rr.Tensor(counts, dim_names=["phase_I", "phase_II"]), static=True
    )
    _log_matrix_grid(rec, labels, counts)
    tabs = []
    for (a, b), pairs in sorted(cells.items()):
        shown = pairs[:episodes_per_cell]
        rec.log(
            cell_path(a, b),
            rr.TextDocument(
                _cell_listing(view, a, b, pairs, len(shown)), media_type=rr.MediaType.MARKDOWN
            ),
            static=True,
        )
        players = []
        for trial, retrial in shown:
            task_id = int(view.value("task_id", retrial))
            seed, repeat = int(view.value("policy_seed", retrial)), repeat_of(view, retrial)
            # one entity per pair: a task and seed meets a cell once per repeat
            base = f"{cell_path(a, b)}/task_{task_id}_seed_{seed}"
            base += f"_repeat_{repeat}/" if repeat else "/"
            log_episode(rec, view, trial, base + "trial/", pictures_only=True)
            log_episode(rec, view, retrial, base + "retrial/", pictures_only=True)
            players.append(
                rrb.Horizontal(
                    _scene_views(view, base + "trial/", "trial")[0],
                    _scene_views(view, base + "retrial/", "re-trial")[0],
                    name=f"task {task_id}, seed {seed}",
                )
            )
        tabs.append(
            rrb.Vertical(
                # only the cell's own list: its episodes' documents are below it
                rrb.TextDocumentView(origin=cell_path(a, b), contents="$origin", name="pairs"),
                rrb.Grid(*players, name="episodes"),
                row_shares=[1, 3],
                name=f"{a} -> {b}",
            )
        )
    overview = rrb.Vertical(
        rrb.TextDocumentView(
            origin="outcome_matrix/table", contents="$origin", name="outcome matrix"
        ),
        rrb.Spatial2DView(
            origin="outcome_matrix/grid", name="counts (rows: trial, columns: re-trial)"
        ),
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
