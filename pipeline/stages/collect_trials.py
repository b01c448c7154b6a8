"""Phase I trials: the frozen trial policy pi_I tries every meta-train task (paper Alg. 1)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import torch

from data_cards import render_card
from pipeline.checkpoints import load_seeds, resolve_device, seed_paths
from pipeline.episode_bank import load_episode_bank
from pipeline.keypoint_encoder import KeypointColumns, dataset_envs
from pipeline.lerobot_io import constant_column, episode_writer
from pipeline.meta_test import demos_of, policy_act_fn
from pipeline.methods import method
from pipeline.registry import stage
from pipeline.rollout import Episode, rollout_in_batches
from pipeline.seeds import small_seed, stream_rng, stream_seed
from pipeline.suites import get_suite
from pipeline.tasks import Split, TaskRecord, split_ranges, write_tasks
from pipeline.typecheck import Count, Device, Distinct, NonEmpty, Positive
from pipeline.workers import map_jobs
from policies.factory import load_policy

TRIAL_FEATURES = {
    "cond_episode_index": {"dtype": "int64", "shape": (1,), "names": None},
    "policy_seed": {"dtype": "int64", "shape": (1,), "names": None},
    "trial_index": {"dtype": "int64", "shape": (1,), "names": None},
    "episode_return": {"dtype": "float32", "shape": (1,), "names": None},
}
TRIAL_DOCS = {
    "cond_episode_index": "episode of the demos dataset (see the card's lineage for its "
    "version) the trial policy was conditioned on",
    "policy_seed": "training seed of the trial policy that acted",
    "trial_index": "l-th trial of this task by this policy seed",
    "episode_return": "the whole episode's return (sum of next.reward)",
}


# pi_I's seeds act in processes of their own (ctx.processes > 1) only from this many trials
# each: below, a process's start (~10 s of imports) costs more than the second core saves
SPLIT_MIN_TRIALS = 500


@dataclass
class TrialsParams:
    trials_per_task: Positive = 1  # L
    # which demo conditions a trial: "first", the one meta-test conditions on (the gripper's
    # only demo in the task's original layout, so trial and pi_II's target demo both see the
    # swapped scene, as trial and re-trial do at test time); "any" of the task's demos
    conditioning_demo: Literal["first", "any"] = "first"
    splits: Annotated[list[Split], NonEmpty(), Distinct()] = field(
        default_factory=lambda: ["meta_train"]
    )
    batch_envs: Positive = 100
    device: Device = "auto"  # auto: the GPU when present
    seed: Count = 0


def _trials_of_seed(
    params: TrialsParams,
    trial_policy: Path,
    demos_root: Path,
    policy_seed: int,
    jobs: list[tuple],
    n_envs: int,
    progress,
    loaded: tuple | None = None,
) -> list[Episode]:
    """pi_I seed ``policy_seed``'s trials of ``jobs``, ``n_envs`` at a time; ``loaded`` (its
    policy, the demos bank) where the caller has them, else read here (in a process of its
    own)."""
    if loaded is None:
        path = seed_paths(trial_policy)[policy_seed]
        policy = load_policy(path, method("wtl_trial").policy_type, resolve_device(params.device))
        demos = load_episode_bank(demos_root, extra=("task_id",), images=policy.config.uses_images)
    else:
        policy, demos = loaded
    envs = dataset_envs(demos_root, demos.header, n_envs, policy.config.uses_images)
    try:
        return trials_in(envs, policy, demos, jobs, params.seed, policy_seed, progress)
    finally:
        envs.close()


def trials_in(
    envs, policy, demos, jobs: list[tuple], seed: int, policy_seed: int, progress=None
) -> list[Episode]:
    """pi_I seed ``policy_seed``'s trials of ``jobs`` ((seed, task, trial, conditioning demo)
    each) in ``envs``, a function of the stage's ``seed`` and the jobs alone."""
    suite = get_suite(demos.header["env_id"])
    mine = demos_of(demos, [j[1] for j in jobs], [j[3] for j in jobs])
    # pi_I samples its actions from torch's generator: seeded here, the trials are a function
    # of the stage's inputs and seed, not of what ran before in the process
    torch.manual_seed(small_seed("trial_actions", seed, policy_seed))
    return rollout_in_batches(
        envs,
        lambda batch: policy_act_fn(
            policy, mine.episodes, batch, sample=True, policy_view=suite.policy_view
        ),
        [suite.task_from_facts(f) for f in mine.facts],
        [stream_seed("trial", seed, policy_seed, j[1].task_id, j[2]) for j in jobs],
        suite.max_steps,
        on_batch=progress,
        info_keys=suite.info_keys,
    )


@stage("collect_trials", params=TrialsParams, output="dataset", inputs=("demos", "trial_policy"))
def collect_trials(params: TrialsParams, ctx) -> None:
    policies = load_seeds(
        ctx.inputs["trial_policy"], method("wtl_trial").policy_type, params.device
    )
    vision = any(p.config.uses_images for p in policies.values())
    demos = load_episode_bank(ctx.inputs["demos"], extra=("task_id",), images=vision)
    suite = get_suite(demos.header["env_id"])
    rng = stream_rng("trial_demos", params.seed)  # which demo conditions each trial (``any``)
    tasks = [t for t in demos.tasks if t.split in params.splits]
    if not tasks:
        raise ValueError(f"collect_trials.splits: no tasks in {params.splits}")
    first = params.conditioning_demo == "first"
    # conditioning demos: per (policy seed, task, trial), the first or one at random
    jobs = [
        (s, t, trial, int(t.episodes[0] if first else rng.choice(t.episodes)))
        for s in policies
        for t in tasks
        for trial in range(params.trials_per_task)
    ]
    bar = ctx.progress(len(jobs), "trials", unit="ep")
    n_envs = min(params.batch_envs, len(jobs))  # one width for every seed: the same batches
    # per pi_I seed, seeded on its own: here one after another, or side by side in processes
    per_seed = [
        (
            params,
            ctx.inputs["trial_policy"],
            ctx.inputs["demos"],
            s,
            [j for j in jobs if j[0] == s],
            n_envs,
        )
        for s in policies
    ]
    if ctx.processes > 1 and len(per_seed) > 1 and len(jobs) / len(per_seed) >= SPLIT_MIN_TRIALS:
        episodes = map_jobs(_trials_of_seed, per_seed, ctx.processes, lambda n, **_: bar.update(n))
    else:
        episodes = [
            _trials_of_seed(*job, bar.update, loaded=(policies[job[3]], demos)) for job in per_seed
        ]
    episodes = [e for seed_episodes in episodes for e in seed_episodes]

    keypoints = KeypointColumns.of(ctx.inputs["demos"], demos.header)
    features = suite.features({**TRIAL_FEATURES, **keypoints.features}, images=vision)
    writer = episode_writer(ctx.output, f"wtl/{ctx.stage}", suite, features, vision)
    records = {t.task_id: TaskRecord(t.task_id, t.split, t.facts, t.description) for t in tasks}
    for (policy_seed, task, trial, cond_episode), episode in zip(jobs, episodes, strict=True):
        n = episode.length
        records[task.task_id].episodes.append(writer.num_episodes)
        episode, keypoint_column = keypoints.split(episode)
        writer.add_episode(
            suite.episode_frames(
                episode,
                task,
                trial,
                **keypoint_column,
                cond_episode_index=constant_column(cond_episode, n, np.int64),
                policy_seed=constant_column(policy_seed, n, np.int64),
                trial_index=constant_column(trial, n, np.int64),
                episode_return=constant_column(episode.ret, n, np.float32),
            ),
            task.description,
        )
    ordered = list(records.values())
    writer.finalize(splits=split_ranges(ordered))
    demos_input = ctx.lineage["inputs"]["demos"]
    write_tasks(ctx.output, suite.env_id, ordered, kind="trials", conditioned_on=demos_input)
    success = float(np.mean([e.success for e in episodes]))
    split_success = {
        s: float(
            np.mean([e.success for j, e in zip(jobs, episodes, strict=True) if j[1].split == s])
        )
        for s in params.splits
    }
    returns = np.array([e.ret for e in episodes])
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title=f"Watch-Try-Learn Phase I trials ({suite.env_id})",
        description=(
            f"{params.trials_per_task} trial(s) per task by the frozen WTL trial policy pi_I, "
            f"for each of its {len(policies)} training seed(s), on the {', '.join(params.splits)} "
            "tasks, with the per-step rewards the task gives. Each trial is conditioned on one "
            "demonstration of its task (feature `cond_episode_index`, an episode of the demos "
            f"dataset `{demos_input['stage']}` version `{demos_input['version']}`), its "
            "actions sampled from pi_I (posterior sampling), in a fresh layout of the task."
        ),
        lineage=ctx.lineage,
        feature_docs={**suite.feature_docs, **TRIAL_DOCS},
        splits=[
            {
                "name": s,
                "episodes": sum(len(r.episodes) for r in ordered if r.split == s),
                "tasks": sum(r.split == s for r in ordered),
                "success": split_success[s],
            }
            for s in params.splits
        ],
        summary={
            "trial policy seeds": sorted(policies),
            "mean episode return": f"{returns.mean():.3f}",
            "trial success rate": f"{success:.3f}",
        },
        tags=["trials"],
    )
