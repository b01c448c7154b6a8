"""Reacher demonstrations: the scripted expert on every task, under the task's own dynamics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from data_cards import render_card
from env.reacher import MAX_EPISODE_STEPS, ReacherTask
from env.reacher_expert import ReacherExpert
from pipeline.lerobot_io import StateDatasetWriter
from pipeline.reacher_data import FEATURE_DOCS, FPS, ROBOT_TYPE, episode_frames, reacher_features
from pipeline.registry import stage
from pipeline.rollout import episode_seed, make_vector_env, rollout_in_batches
from pipeline.tasks import SPLITS, TaskRecord, split_ranges, write_tasks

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
    if params.demos_per_task < 2:
        raise ValueError("reacher_demos.demos_per_task: meta-training needs at least 2 per task")
    tasks = sample_tasks(params)
    jobs = [(t, k) for t in tasks for k in range(params.demos_per_task)]
    writer = StateDatasetWriter(ctx.output, f"wtl/{ctx.stage}", FPS, reacher_features(), ROBOT_TYPE)
    expert = ReacherExpert()
    envs = make_vector_env(ENV_ID, min(params.batch_envs, len(jobs)))
    bar = ctx.progress(len(jobs), "demos", unit="ep")
    tasks_of_jobs = [ReacherTask.from_any(t.facts) for t, _ in jobs]
    episodes = rollout_in_batches(
        envs,
        lambda index: expert.batch_policy([tasks_of_jobs[i] for i in index]),
        tasks_of_jobs,
        [episode_seed(params.seed, t.task_id, k) for t, k in jobs],
        MAX_EPISODE_STEPS,
        on_batch=bar.update,
    )
    successes = {split: [] for split in SPLITS}
    for (record, k), episode in zip(jobs, episodes, strict=True):
        record.episodes.append(writer.num_episodes)
        writer.add_episode(episode_frames(episode, record, k), record.description)
        successes[record.split].append(episode.success)
    envs.close()
    writer.finalize(splits=split_ranges(tasks))
    write_tasks(ctx.output, ENV_ID, tasks, kind="demonstrations")
    rows = [
        {
            "name": split,
            "episodes": len(successes[split]),
            "tasks": sum(t.split == split for t in tasks),
            "success": float(np.mean(successes[split])),
        }
        for split in SPLITS
        if successes[split]
    ]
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
        splits=rows,
        summary={"env": ENV_ID, "demonstrations per task": params.demos_per_task},
        tags=["reacher", "demonstrations"],
    )
