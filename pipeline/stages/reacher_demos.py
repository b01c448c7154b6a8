"""Reacher demonstrations: the scripted expert on every task, each demonstration in a
demonstrator's body whose joint orientation is drawn independently of the task's (paper
appendix B), so a demonstration shows the target but not the agent's dynamics."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from data_cards import render_card
from pipeline.demos import record_demonstrations
from pipeline.registry import stage
from pipeline.suites.reacher import FEATURE_DOCS, SUITE, sample_tasks
from pipeline.tasks import SPLITS
from pipeline.typecheck import AtLeast, Count, Positive


@dataclass
class ReacherDemosParams:
    n_train_tasks: Positive = 2000
    n_val_tasks: Count = 100
    n_test_tasks: Count = 200
    demos_per_task: Annotated[int, AtLeast(2)] = 2  # meta-training imitates another demo
    batch_envs: Positive = 64  # episodes stepped side by side
    seed: Count = 0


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
            "(inverse kinematics + PD control). A task is the target to reach and, per joint, "
            "whether the agent's action is reversed; the two target positions are new in every "
            "episode and the observation never says which target is right. Each demonstration "
            "is made in a demonstrator's own body: per joint reversed with probability 0.5, "
            "independently of the task's (`demonstrator_reversed`, paper appendix B), so its "
            "commands (`demonstrator_action`) do not reveal the agent's dynamics; `action` is "
            "the imitation target, the agent's command for the same joint torques."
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
