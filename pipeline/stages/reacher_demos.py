"""Reacher demonstrations: the scripted expert on every task, under the task's own dynamics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from data_cards import render_card
from env.reacher import ReacherTask
from pipeline.demos import record_demonstrations
from pipeline.reacher_data import FEATURE_DOCS
from pipeline.registry import stage
from pipeline.suites import get_suite
from pipeline.tasks import SPLITS, TaskRecord

ENV_ID = "wtl/Reacher-v0"


@dataclass
class ReacherDemosParams:
    n_train_tasks: int = 2000
    n_val_tasks: int = 100
    n_test_tasks: int = 200
    demos_per_task: int = 2
    batch_envs: int = 64  # episodes stepped side by side
    seed: int = 0


def sample_tasks(params: ReacherDemosParams) -> list[TaskRecord]:
    rng = np.random.default_rng(params.seed)
    counts = dict(
        zip(SPLITS, (params.n_train_tasks, params.n_val_tasks, params.n_test_tasks), strict=True)
    )
    records = []
    for split in SPLITS:
        for _ in range(counts[split]):
            task = ReacherTask.sample(rng)
            task_id = len(records)
            records.append(TaskRecord(task_id, split, task.to_dict(), describe(task_id, task)))
    return records


def describe(task_id: int, task: ReacherTask) -> str:
    flips = ",".join("reversed" if r else "normal" for r in task.reversed)
    return f"reacher task {task_id}: reach target {task.target} (joints {flips})"


@stage("reacher_demos", params=ReacherDemosParams, output="dataset")
def reacher_demos(params: ReacherDemosParams, ctx) -> None:
    run = record_demonstrations(
        ctx,
        get_suite(ENV_ID),
        sample_tasks(params),
        params.demos_per_task,
        params.batch_envs,
        params.seed,
    )
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title="Watch-Try-Learn reacher: expert demonstrations",
        description=(
            f"{params.demos_per_task} demonstrations per task by the scripted reacher expert "
            "(inverse kinematics + PD control), acting under each task's own dynamics, so "
            "the actions are the right imitation targets. A task is the target to reach and, "
            "per joint, whether its action is reversed; the two target positions are new in "
            "every episode. The observation never says which target is right."
        ),
        lineage=ctx.lineage,
        feature_docs=FEATURE_DOCS,
        splits=run.splits,
        summary={
            "env": ENV_ID,
            "demonstrations per task": params.demos_per_task,
            "failed demonstrations re-recorded (new reset seed)": run.retried,
        },
        tags=["reacher", "demonstrations"],
    )
