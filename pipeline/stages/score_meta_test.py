"""Scoring the meta-test rollouts: per method the mean with its 95% interval (overall and per
task group), paired differences between methods, the learning curve, the WTL outcome matrix
(paper Table 3; overall and per task group), Figures 4 and 6 and, on request, the matrix
as a rerun recording.

Everything comes from the rollouts dataset, read once into memory, so changing an interval
method or a plot re-runs this stage in seconds and no episode.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Annotated

from pipeline.episode_bank import KEYPOINTS
from pipeline.plots import group_bars_plot, learning_curve_plot
from pipeline.registry import stage
from pipeline.results import RESULTS_FILE, results_key
from pipeline.scoring import Grids, learning_curves, score_table
from pipeline.seeds import stream_rng
from pipeline.statistics import REPLICATES
from pipeline.typecheck import AtLeast, Count
from pipeline.viz import (
    DatasetView,
    outcome_matrix,
    outcome_matrix_per_group,
    write_summary_recording,
)

SUMMARY_RECORDING = "summary.rrd"


@dataclass
class ScoreParams:
    replicates: Annotated[int, AtLeast(100)] = REPLICATES  # bootstrap replicates per interval
    summary_recording: bool = False  # also write summary.rrd: the outcome matrix in rerun
    seed: Count = 0  # the bootstrap's resampling stream


@stage("score_meta_test", params=ScoreParams, output="results", inputs=("rollouts",))
def score_meta_test(params: ScoreParams, ctx) -> None:
    view = DatasetView.open(ctx.inputs["rollouts"])
    suite, grids = view.suite, Grids(view.bank, view.suite)
    rng = stream_rng("bootstrap", params.seed)
    split = view.bank.tasks[0].split if view.bank.tasks else "meta_test"
    table, paired = score_table(grids, suite.group_name, params.replicates, rng)
    labels, counts, cells = outcome_matrix(view)
    keypoints = KEYPOINTS in view.info["features"]
    sees = "vision" if view.camera_keys else "keypoints" if keypoints else "state"
    name = results_key(suite, sees)
    body = {
        name: table,
        "differences": {name: paired},
        "curves": {name: learning_curves(grids, params.replicates, rng)},
        "outcome_matrices": {
            name: {
                "rows": "phase I (trial, pi_I)",
                "columns": "phase II (re-trial, pi_II)",
                "labels": list(labels),
                "counts": counts.tolist(),
                f"per_{suite.group_name}": outcome_matrix_per_group(view, labels, cells),
            }
        },
    }
    (ctx.output / "meta").mkdir(parents=True, exist_ok=True)
    (ctx.output / "meta" / RESULTS_FILE).write_text(json.dumps(body, indent=2) + "\n")
    if suite.metric == "success_rate":
        group_bars_plot(
            table,
            suite.group_name,
            ctx.output / "figure6.png",
            title=f"{name}: {split} success rate (95% CI, bootstrap over tasks x seeds)",
        )
    learning_curve_plot(
        body["curves"][name],
        table,
        suite.metric,
        ctx.output / "figure4.png",
        title=f"{name}: {split} {suite.metric} after one demo (+ one trial)",
    )
    if params.summary_recording:
        write_summary_recording(view, ctx.output / SUMMARY_RECORDING)
