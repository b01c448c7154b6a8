"""Meta-test rollouts (paper Algorithm 2): every episode of BC, MIL, WTL's trial and re-trial
and the scripted expert on the held-out tasks, and of each training snapshot on the
learning-curve tasks, as one LeRobot dataset. Nothing is scored here (``score_meta_test``
computes the results from this dataset), so rescoring or replotting re-runs no episode.

``repeats`` > 1 runs Algorithm 2 that many times per task and training seed, each repeat in
layouts of its own (the same conditioning demo): the paper scores one episode per task and
run, and a success is a coin flip per episode, so repeats narrow the intervals without
training more seeds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from data_cards import render_card
from pipeline.checkpoints import resolve_device, seed_paths, snapshot_paths
from pipeline.episode_bank import load_episode_bank
from pipeline.keypoint_encoder import KeypointColumns, dataset_envs
from pipeline.lerobot_io import constant_column, episode_writer
from pipeline.meta_test import (
    Demos,
    MetaTestResult,
    demos_of,
    pad_episodes,
    protocol_seeds,
    run_meta_test,
)
from pipeline.methods import PHASES, POLICY_METHODS, code_labels, method
from pipeline.registry import stage
from pipeline.rollout import Episode
from pipeline.suites import get_suite
from pipeline.tasks import Split, TaskRecord, split_ranges, write_tasks
from pipeline.typecheck import Count, Device, Positive
from pipeline.workers import map_jobs
from policies.factory import load_policy, load_policy_config

FINAL = -1  # `snapshot_step` of the final checkpoints' episodes (the meta-test result)
# seeds roll out in processes of their own (ctx.processes > 1) only from this many meta-test
# episodes per seed: below, a process's start (~10 s of imports) costs more than it saves
SPLIT_MIN_EPISODES = 100

ROLLOUT_FEATURES = {
    name: {"dtype": dtype, "shape": (1,), "names": None}
    for name, dtype in [
        ("method", "int64"),
        ("phase", "int64"),
        ("policy_seed", "int64"),
        ("snapshot_step", "int64"),
        ("cond_episode_index", "int64"),
        ("trial_episode_index", "int64"),
        ("repeat_index", "int64"),
        ("episode_return", "float32"),
    ]
}
ROLLOUT_DOCS = {
    "method": ", ".join(f"{code} = {name}" for code, name in code_labels().items()),
    "phase": ", ".join(f"{i} = {p}" for i, p in enumerate(PHASES)),
    "policy_seed": "training seed of the evaluated policy (-1: the expert)",
    "snapshot_step": "-1: the final checkpoint on every task (the meta-test result); n: the "
    "snapshot after n training steps, on the learning-curve tasks",
    "cond_episode_index": "the demonstration (episode of the demos dataset) conditioned on",
    "trial_episode_index": "for re-trials: the episode of this dataset that was the trial "
    "(-1: none)",
    "repeat_index": "which run of Algorithm 2 on this task and seed (each in layouts of its "
    "own; the learning curve's: 0)",
    "episode_return": "the whole episode's return",
}


@dataclass
class RolloutsParams:
    split: Split = "meta_test"
    n_tasks: Count = 0  # 0: every task of the split
    repeats: Positive = 1  # runs of Algorithm 2 per task and training seed (the paper: 1)
    curve_tasks: Count = 50  # tasks per learning-curve point (the paper: 50)
    batch_envs: Positive = 200
    device: Device = "auto"  # auto: the GPU when present
    seed: Count = 0


def conditioning_demos(bank, split: str, n_tasks: int) -> Demos:
    """Each ``split`` task's first demonstration (the first ``n_tasks`` tasks; 0: all)."""
    tasks = bank.tasks_in(split)
    if not tasks:
        raise ValueError(f"meta_test_rollouts.split: no {split!r} tasks in the demos dataset")
    tasks = tasks[:n_tasks] if n_tasks > 0 else tasks
    return demos_of(bank, tasks, [t.episodes[0] for t in tasks])


def evaluated_methods(inputs: dict) -> list[str]:
    methods = [m for m in POLICY_METHODS if m in inputs]
    if not methods:
        raise ValueError(f"meta_test_rollouts: bind at least one of {list(POLICY_METHODS)}")
    for name in methods:
        needs = method(name).needs
        if needs and needs not in inputs:
            raise ValueError(f"meta_test_rollouts: {name!r} re-tries after {needs!r}: bind it too")
    return methods


def common_seeds(inputs: dict, methods: list[str]) -> list[int]:
    per_method = {m: set(seed_paths(inputs[m])) for m in methods}
    seeds = set.intersection(*per_method.values())
    if not seeds or any(s != seeds for s in per_method.values()):
        raise ValueError(
            f"meta_test_rollouts: the checkpoints' training seeds differ: {per_method}"
        )
    return sorted(seeds)


def seed_policies(inputs: dict, methods: list[str], seed: int, device: str) -> dict[str, Any]:
    """Training seed ``seed``'s final checkpoint of each method, loaded."""
    return {
        name: load_policy(seed_paths(inputs[name])[seed], method(name).policy_type, device)
        for name in methods
    }


@dataclass
class Run:
    """One method's episodes to write: whose, at which snapshot, of which tasks."""

    seed: int  # policy seed (-1: the expert)
    method: str
    step: int  # snapshot step, FINAL for the final checkpoints
    episodes: list[Episode]
    demos: Demos
    trial_step: int = FINAL  # re-trials: the step of the trial policy's run they re-try after
    repeat: int = 0  # which run of Algorithm 2 on these tasks


def result_runs(seed: int, result: MetaTestResult, demos: Demos, repeat: int = 0) -> list[Run]:
    return [
        Run(seed, name, FINAL, episodes, demos, repeat=repeat)
        for name, episodes in result.episodes.items()
    ]


def curve_runs(suite, envs, inputs, methods, demos: Demos, seeds, params) -> list[Run]:
    """Every snapshot of every method on the first ``curve_tasks`` tasks. pi_II's snapshots
    re-try after the final pi_I's trial: the episodes of pi_I's last snapshot."""
    small = demos.subset(np.arange(min(params.curve_tasks, len(demos))))
    device = resolve_device(params.device)
    runs = []
    for seed in seeds:
        trials, trial_step = None, FINAL
        for name in methods:
            snapshots = snapshot_paths(seed_paths(inputs[name])[seed])
            for step, path in snapshots.items():
                policy = load_policy(path, method(name).policy_type, device)
                episodes = run_meta_test(
                    suite,
                    envs,
                    small,
                    {name: policy},
                    protocol_seeds(params.seed, small.task_ids, seed, snapshot_step=step),
                    include_expert=False,
                    trials=trials if name == "wtl" else None,
                ).episodes[name]
                runs.append(Run(seed, name, step, episodes, small, trial_step))
                if name == "wtl_trial" and step == max(snapshots):
                    trials, trial_step = pad_episodes(episodes, suite.policy_view), step
    return runs


@dataclass
class _Setting:
    """What every seed's episodes are rolled out in: the suite, the conditioning demos and a
    vector env of the stage's width."""

    suite: Any
    bank: Any
    demos: Demos
    envs: Any
    vision: bool
    keypoints: KeypointColumns  # how the episodes' keypoints are written (if they have any)


def _setting(params: RolloutsParams, inputs: dict, vision: bool) -> _Setting:
    bank = load_episode_bank(inputs["demos"], extra=("task_id",), images=vision)
    suite = get_suite(bank.header["env_id"])
    demos = conditioning_demos(bank, params.split, params.n_tasks)
    width = min(params.batch_envs, len(demos))
    envs = dataset_envs(inputs["demos"], bank.header, width, vision)
    keypoints = KeypointColumns.of(inputs["demos"], bank.header)
    return _Setting(suite, bank, demos, envs, vision, keypoints)


def _seed_runs(
    params: RolloutsParams,
    inputs: dict,
    methods: list[str],
    seed: int,
    with_expert: bool,
    progress: Callable[..., None],
    setting: _Setting | None = None,
) -> tuple[list[Run], list[Run]]:
    """One training seed's meta-test episodes (the expert's too, ``with_expert``) and its
    learning-curve episodes; each run of Algorithm 2 seeds its own streams, so seeds can run
    in any order or side by side. In a process of its own (``setting`` None) it sets up its
    own demos and env."""
    finals = seed_policies(inputs, methods, seed, resolve_device(params.device))
    own = setting is None
    if own:
        setting = _setting(params, inputs, vision=False)  # split only without camera views
    try:
        demos, runs = setting.demos, []
        for repeat in range(params.repeats):
            result = run_meta_test(
                setting.suite,
                setting.envs,
                demos,
                finals,
                protocol_seeds(params.seed, demos.task_ids, seed, repeat=repeat),
                include_expert=with_expert,
                on_batch=progress,
            )
            if with_expert:
                expert = result.episodes.pop("expert")
                runs.append(Run(-1, "expert", FINAL, expert, demos, repeat=repeat))
            runs += result_runs(seed, result, demos, repeat)
        curves = curve_runs(setting.suite, setting.envs, inputs, methods, demos, [seed], params)
    finally:
        if own:
            setting.envs.close()
    return runs, curves


def _uses_images(inputs: dict, methods: list[str]) -> bool:
    """Whether a method's first seed reads camera frames (its config alone, no weights)."""
    return any(
        load_policy_config(path, method(name).policy_type).uses_images
        for name in methods
        for path in list(seed_paths(inputs[name]).values())[:1]
    )


@stage(
    "meta_test_rollouts",
    params=RolloutsParams,
    output="dataset",
    inputs=("demos",),
    optional_inputs=POLICY_METHODS,
)
def meta_test_rollouts(params: RolloutsParams, ctx) -> None:
    """Every seed's episodes (here one after another, or side by side in processes of their
    own with ``ctx.processes`` > 1: the same episodes), written in one dataset."""
    methods = evaluated_methods(ctx.inputs)
    seeds = common_seeds(ctx.inputs, methods)
    setting = _setting(params, ctx.inputs, _uses_images(ctx.inputs, methods))
    demos = setting.demos
    repeats = params.repeats
    bar = ctx.progress(
        len(demos) * repeats * (1 + len(methods) * len(seeds)), "meta-test", unit="ep"
    )
    episodes_per_seed = len(demos) * repeats * (1 + len(methods))
    split = (
        not setting.vision  # camera episodes: too big to send between processes
        and ctx.processes > 1
        and len(seeds) > 1
        and episodes_per_seed >= SPLIT_MIN_EPISODES
    )
    jobs = [(params, ctx.inputs, methods, seed, i == 0) for i, seed in enumerate(seeds)]
    try:
        if split:
            pieces = map_jobs(_seed_runs, jobs, ctx.processes, lambda n, **_: bar.update(n))
        else:
            pieces = [_seed_runs(*job, bar.update, setting) for job in jobs]
    finally:
        setting.envs.close()
    runs = [run for finals, _ in pieces for run in finals]  # the expert, then seed by seed
    runs += [run for _, curves in pieces for run in curves]
    write_rollouts(ctx, setting, runs, params.split, repeats)


def write_rollouts(ctx, setting: _Setting, runs: list[Run], split, repeats: int = 1) -> None:
    """Every run's episodes, trials before the re-trials that used them."""
    suite, bank, demos, vision = setting.suite, setting.bank, setting.demos, setting.vision
    keypoints = setting.keypoints
    features = suite.features({**ROLLOUT_FEATURES, **keypoints.features}, images=vision)
    writer = episode_writer(ctx.output, f"wtl/{ctx.stage}", suite, features, vision)
    descriptions = {t.task_id: t.description for t in bank.tasks}
    records = {
        int(t): TaskRecord(int(t), split, f, descriptions[int(t)])
        for t, f in zip(demos.task_ids, demos.facts, strict=True)
    }
    # (seed, step, repeat, task) -> trial episode
    trial_index: dict[tuple[int, int, int, int], int] = {}
    for run in runs:
        for i, episode in enumerate(run.episodes):
            task_id = int(run.demos.task_ids[i])
            trial = -1
            if run.method == "wtl_trial":
                trial_index[(run.seed, run.step, run.repeat, task_id)] = writer.num_episodes
            elif run.method == "wtl":
                trial = trial_index[(run.seed, run.trial_step, run.repeat, task_id)]
            n = episode.length
            extra = {
                "method": method(run.method).code,
                "phase": PHASES.index(method(run.method).phase),
                "policy_seed": run.seed,
                "snapshot_step": run.step,
                "cond_episode_index": int(run.demos.source_episodes[i]),
                "trial_episode_index": trial,
                "repeat_index": run.repeat,
            }
            episode, keypoint_column = keypoints.split(episode)
            frames = suite.episode_frames(
                episode,
                records[task_id],
                0,
                **keypoint_column,
                **{k: constant_column(v, n, np.int64) for k, v in extra.items()},
                episode_return=constant_column(episode.ret, n, np.float32),
            )
            records[task_id].episodes.append(writer.num_episodes)
            writer.add_episode(frames, records[task_id].description)
    ordered = list(records.values())
    writer.finalize(splits=split_ranges(ordered))
    write_tasks(
        ctx.output, suite.env_id, ordered, kind="evaluation_rollouts", methods=method_names()
    )
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title=f"Watch-Try-Learn meta-test rollouts ({suite.env_id})",
        description=(
            f"Every episode of the meta-test protocol (paper Algorithm 2) on {len(demos)} "
            f"held-out {split} tasks, for every training seed, {repeats} time(s) per task "
            "(`repeat_index`, each in layouts of its own): for each task one "
            "demonstration, WTL's trial with pi_I (phase `trial`), its re-trial with pi_II "
            "(phase `retrial`), and one episode each of BC, MIL and the scripted expert "
            "(`snapshot_step` -1); and every training snapshot's episodes on the "
            "learning-curve tasks. The scoring stage computes the results from this dataset."
        ),
        lineage=ctx.lineage,
        feature_docs={**suite.feature_docs, **ROLLOUT_DOCS},
        tags=["evaluation"],
    )


def method_names() -> list[str]:
    """``method`` codes 0..n -> names (the task table's ``methods``, index = code)."""
    labels = code_labels()
    return [labels[code] for code in range(max(labels) + 1)]
