"""Meta-World demonstrations: its scripted expert policies on its benchmark's tasks, each
demonstration through a demonstrator's own hand (axes drawn independently of the task's)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from data_cards import render_card
from pipeline.demos import record_demonstrations
from pipeline.registry import stage
from pipeline.suites.metaworld import FEATURE_DOCS, SUITE, sample_tasks
from pipeline.typecheck import AtLeast, Count, Positive


@dataclass
class MetaWorldDemosParams:
    benchmark: str = "ML10"  # or "ML1:<env name>", e.g. "ML1:reach-v3"
    benchmark_seed: Count = 0  # Meta-World's own seed for its goal draws
    # goals per environment (Meta-World draws 50 per environment and split)
    train_goals: Positive = 40
    val_goals: Count = 10  # the last train goals: Meta-World has no meta_val
    test_goals: Positive = 50
    hands_per_goal: Positive = 1  # tasks per goal, each with its own hand axes
    demos_per_task: Annotated[int, AtLeast(2)] = 2
    batch_envs: Positive = 32
    seed: Count = 0


@stage("metaworld_demos", params=MetaWorldDemosParams, output="dataset")
def metaworld_demos(params: MetaWorldDemosParams, ctx) -> None:
    goals = {
        "meta_train": params.train_goals,
        "meta_val": params.val_goals,
        "meta_test": params.test_goals,
    }
    tasks = sample_tasks(
        params.benchmark, params.benchmark_seed, goals, params.seed, params.hands_per_goal
    )
    run = record_demonstrations(
        ctx, SUITE, tasks, params.demos_per_task, params.batch_envs, params.seed
    )
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title=f"Watch-Try-Learn on Meta-World {params.benchmark}: expert demonstrations",
        description=(
            f"{params.demos_per_task} demonstrations per task by Meta-World's scripted "
            f"policies on its {params.benchmark} benchmark (benchmark seed "
            f"{params.benchmark_seed}): its train tasks are meta-train (the last "
            f"{params.val_goals} goals of each environment meta_val), its test tasks "
            "meta-test. The goal is hidden from the observation, as in Meta-World's "
            "meta-learning benchmarks. Each task reverses some of the agent's hand axes, and "
            "each demonstration is made through a demonstrator's own hand (axes drawn "
            "independently of the task's, `demonstrator_reversed`): a demonstration shows "
            "the goal, a trial the agent's axes. Episodes end at Meta-World's success."
        ),
        lineage=ctx.lineage,
        feature_docs=FEATURE_DOCS,
        splits=run.splits,
        summary={
            "env": SUITE.env_id,
            "benchmark": params.benchmark,
            "demonstrations per task": params.demos_per_task,
            "tasks": len(tasks),
            "tasks per goal (hand axes of their own)": params.hands_per_goal,
            "failed demonstrations re-recorded (new reset seed)": run.retried,
        },
        tags=["metaworld", "demonstrations", "manipulation"],
    )
