"""Reacher demonstrations: the scripted expert on every task, under the task's own dynamics."""

from __future__ import annotations

from dataclasses import dataclass

from data_cards import render_card
from pipeline.demos import record_demonstrations
from pipeline.registry import stage
from pipeline.suites.reacher import FEATURE_DOCS, SUITE, sample_tasks
from pipeline.tasks import SPLITS


@dataclass
class ReacherDemosParams:
    n_train_tasks: int = 2000
    n_val_tasks: int = 100
    n_test_tasks: int = 200
    demos_per_task: int = 2
    batch_envs: int = 64  # episodes stepped side by side
    seed: int = 0


@stage("reacher_demos", params=ReacherDemosParams, output="dataset")
def reacher_demos(params: ReacherDemosParams, ctx) -> None:
    counts = (params.n_train_tasks, params.n_val_tasks, params.n_test_tasks)
    run = record_demonstrations(
        ctx,
        SUITE,
        sample_tasks(dict(zip(SPLITS, counts, strict=True)), params.seed),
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
            "env": SUITE.env_id,
            "demonstrations per task": params.demos_per_task,
            "failed demonstrations re-recorded (new reset seed)": run.retried,
        },
        tags=["reacher", "demonstrations"],
    )
