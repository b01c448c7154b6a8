"""Gripper demonstrations (paper protocol): per task, demo 0 in the task's original layout,
every further demo in a freshly swapped one, so a conditioning demo and its target demo
disagree on what "left" means."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from data_cards import render_card
from pipeline.demos import ExecutedNoise, record_demonstrations
from pipeline.registry import stage
from pipeline.suites.gripper import (
    FEATURE_DOCS,
    HELD_OUT_SETS,
    IMAGE_KEY,
    N_SETS,
    SUITE,
    select_tasks,
)
from pipeline.tasks import SPLITS
from pipeline.typecheck import AtLeast, Count, Positive

HAND_ACTION_DIMS = (0, 1, 2)  # the action's commanded hand position (env.gripper.observation)


@dataclass
class GripperDemosParams:
    demos_per_task: Annotated[int, AtLeast(2)] = 2  # meta-training imitates another demo
    # how many object sets of each split to use (the paper: 86 / 5 / 5, all 768 tasks);
    # smaller presets take the first sets of each split
    train_sets: Positive = N_SETS - 2 * HELD_OUT_SETS
    val_sets: Count = HELD_OUT_SETS
    test_sets: Count = HELD_OUT_SETS
    # meta-train tasks beyond the paper's, per (set, family, type) (env.gripper.tasks)
    extra_train_tasks: Count = 0
    images: bool = False  # add the scene camera (video) for vision policies
    # DART: std (metres) of Gaussian noise on the commanded hand position (action x, y, z)
    # that the meta-train demos execute; the recorded action stays the expert's command.
    # Held-out demos (what policies are conditioned on at test time) are recorded without it
    executed_noise: Annotated[float, AtLeast(0)] = 0.0
    batch_envs: Positive = 64
    seed: Count = 0


@stage("gripper_demos", params=GripperDemosParams, output="dataset")
def gripper_demos(params: GripperDemosParams, ctx) -> None:
    limits = (params.train_sets, params.val_sets, params.test_sets)
    tasks = select_tasks(
        dict(zip(SPLITS, limits, strict=True)), params.extra_train_tasks, params.seed
    )
    run = record_demonstrations(
        ctx,
        SUITE,
        tasks,
        params.demos_per_task,
        params.batch_envs,
        params.seed,
        images=params.images,
        noise=ExecutedNoise(params.executed_noise, HAND_ACTION_DIMS)
        if params.executed_noise
        else None,
    )
    docs = dict(FEATURE_DOCS)
    if not params.images:
        docs.pop(IMAGE_KEY)
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title="Watch-Try-Learn gripper suite: expert demonstrations",
        description=(
            f"{params.demos_per_task} demonstrations per task by the scripted gripper "
            "demonstrator, for button pressing, grasping, sliding and pick and place, two "
            "task types each (paper appendix A.2), one kitchenware object set per task. "
            "Demonstration 0 of a task is shown in the task's original layout; every other "
            "in a swapped layout (objects moved to the other half of the table, buttons "
            "swapped), the scene every later episode of the task sees. Held-out splits use "
            "object sets whose objects appear in no training set."
        ),
        lineage=ctx.lineage,
        feature_docs=docs,
        splits=run.splits,
        summary={
            "env": SUITE.env_id,
            "demonstrations per task": params.demos_per_task,
            "tasks": len(tasks),
            "failed demonstrations re-recorded (new reset seed)": run.retried,
            "images": "scene camera 300x220 (video)" if params.images else "none (state only)",
            "noise executed by the meta-train demos (DART; recorded: the expert's command)": (
                f"Gaussian, std {params.executed_noise} m on the commanded hand position"
                if params.executed_noise
                else "none"
            ),
        },
        tags=["gripper", "demonstrations", "manipulation"],
    )
