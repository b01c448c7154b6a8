"""Recording expert demonstrations into a dataset: shared by every suite's demos stage."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.lerobot_io import episode_writer
from pipeline.rollout import image_observations, make_vector_env, rollout_in_batches
from pipeline.seeds import stream_rng, stream_seed
from pipeline.suites import Suite
from pipeline.tasks import SPLITS, TaskRecord, split_ranges, write_tasks

MAX_RETRIES = 3  # a failed demonstration is re-recorded from a new reset seed, this often
RETRY_ENVS = 4


@dataclass
class DemoRun:
    """What a demos stage needs to say in its card."""

    splits: list[dict]  # per split: name, episodes, tasks, success
    retried: int  # demonstrations that failed at first and were re-recorded


def record_demonstrations(
    ctx,
    suite: Suite,
    tasks: list[TaskRecord],
    demos_per_task: int,
    batch_envs: int,
    seed: int,
    images: bool = False,
) -> DemoRun:
    """Roll out ``suite``'s expert ``demos_per_task`` times per task and write the dataset.

    Demonstration k of a task runs in ``suite.demonstration_task(facts, k, rng)`` (``rng``:
    the ``demonstrator`` stream of (seed, task id, k)); its reset seed and the expert's habits
    come from the ``demo`` and ``demo_style`` streams of (seed, task id, k, attempt), attempt
    0 unless a failed demonstration is re-recorded. Episodes are written task by task, splits
    in order.
    """
    if demos_per_task < 2:
        raise ValueError(f"{ctx.stage}.demos_per_task: meta-training needs at least 2 per task")
    jobs = [(t, k) for t in tasks for k in range(demos_per_task)]
    env_tasks = [
        suite.demonstration_task(t.facts, k, stream_rng("demonstrator", seed, t.task_id, k))
        for t, k in jobs
    ]
    repo_id = f"wtl/{ctx.stage}"
    features = suite.features(images=images)
    writer = episode_writer(ctx.output, repo_id, suite, features, images)
    env_kwargs = image_observations(images)
    envs = make_vector_env(suite.env_id, min(batch_envs, len(jobs)), **env_kwargs)
    bar = ctx.progress(len(jobs), "demos", unit="ep")
    successes: dict[str, list[bool]] = {split: [] for split in SPLITS}
    # write batch by batch: image episodes are too big to hold all at once
    width, retried = envs.num_envs, 0
    # re-recordings are few: a narrow vector env, so they do not pay for a full batch
    retry_envs = make_vector_env(suite.env_id, min(RETRY_ENVS, width), **env_kwargs)

    def demonstrate(index: list[int], attempt: int) -> list:
        keys = [(seed, jobs[i][0].task_id, jobs[i][1], attempt) for i in index]
        styles = [stream_seed("demo_style", *k) for k in keys]
        return rollout_in_batches(
            retry_envs if attempt else envs,
            lambda batch: suite.expert_policy(
                [env_tasks[index[i]] for i in batch], [styles[i] for i in batch]
            ),
            [env_tasks[i] for i in index],
            [stream_seed("demo", *k) for k in keys],
            suite.max_steps,
            info_keys=suite.info_keys,
        )

    for start in range(0, len(jobs), width):
        index = list(range(start, min(start + width, len(jobs))))
        episodes = demonstrate(index, 0)
        for attempt in range(1, MAX_RETRIES + 1):
            failed = [j for j, episode in enumerate(episodes) if not episode.success]
            if not failed:
                break
            if attempt == 1:
                retried += len(failed)
            for j, episode in zip(
                failed, demonstrate([index[j] for j in failed], attempt), strict=True
            ):
                episodes[j] = episode
        for i, episode in zip(index, episodes, strict=True):
            record, k = jobs[i]
            record.episodes.append(writer.num_episodes)
            frames = suite.episode_frames(episode, record, k, env_task=env_tasks[i])
            writer.add_episode(frames, record.description)
            successes[record.split].append(episode.success)
        bar.update(len(index))
    envs.close()
    retry_envs.close()
    writer.finalize(splits=split_ranges(tasks))
    write_tasks(ctx.output, suite.env_id, tasks, kind="demonstrations")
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
    return DemoRun(rows, retried)
