"""Meta-test evaluation (paper Algorithm 2) of BC, MIL and WTL against the scripted expert.

Materialises the evaluation-rollouts dataset: every episode (method, phase, task, training
seed, return), with the results file ``meta/wtl_results.json`` and the learning-curve plot
``figure4.png`` inside it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from data_cards import render_card
from pipeline.checkpoints import load_seeds, resolve_device, seed_paths, snapshot_paths
from pipeline.episode_bank import load_episode_bank
from pipeline.lerobot_io import constant_column, episode_writer
from pipeline.meta_test import METHODS, PHASE_OF, PHASES, Demos, run_meta_test, summary
from pipeline.plots import group_bars_plot, learning_curve_plot
from pipeline.registry import stage
from pipeline.results import RESULTS_FILE
from pipeline.rollout import image_observations, make_vector_env
from pipeline.suites import get_suite
from pipeline.tasks import TaskRecord, split_ranges, write_tasks
from pipeline.viz import DatasetView, outcome_matrix, write_summary_recording
from policies.factory import load_policy

POLICY_METHODS = ("bc", "mil", "wtl_trial", "wtl")
OPTIONAL_METHODS = ("mil_maml",)  # evaluated beside the others when bound in deps


def policy_methods(inputs: dict) -> list[str]:
    return [m for m in (*POLICY_METHODS, *OPTIONAL_METHODS) if m in inputs]


SUMMARY_RECORDING = "summary.rrd"

ROLLOUT_FEATURES = {
    name: {"dtype": dtype, "shape": (1,), "names": None}
    for name, dtype in [
        ("method", "int64"),
        ("phase", "int64"),
        ("policy_seed", "int64"),
        ("cond_episode_index", "int64"),
        ("trial_episode_index", "int64"),
        ("episode_return", "float32"),
    ]
}
ROLLOUT_DOCS = {
    "method": f"{', '.join(f'{i} = {m}' for i, m in enumerate(METHODS))}",
    "phase": f"{', '.join(f'{i} = {p}' for i, p in enumerate(PHASES))}",
    "policy_seed": "training seed of the evaluated policy (-1: the expert)",
    "cond_episode_index": "the demonstration (episode of the demos dataset) conditioned on",
    "trial_episode_index": "for re-trials: the episode of this dataset that was the trial "
    "(-1: none)",
    "episode_return": "the whole episode's return",
}


@dataclass
class EvaluateParams:
    split: str = "meta_test"
    n_tasks: int = 0  # 0: every task of the split
    curve_tasks: int = 50  # tasks per learning-curve point (the paper: 50)
    batch_envs: int = 200
    device: str = "auto"  # auto: the GPU when present
    seed: int = 0
    summary_recording: bool = False  # also write summary.rrd: the outcome matrix in rerun


def meta_test_demos(bank, split: str, n_tasks: int) -> Demos:
    tasks = [t for t in bank.tasks if t.split == split]
    if not tasks:
        raise ValueError(f"evaluate.split: no {split!r} tasks in the demos dataset")
    tasks = tasks[:n_tasks] if n_tasks > 0 else tasks
    first = np.array([t.episodes[0] for t in tasks])
    return Demos(
        [t.facts for t in tasks],
        np.array([t.task_id for t in tasks]),
        bank.states[first],
        bank.lengths[first],
        first,
        None if bank.images is None else bank.images[first],
        bank.actions[first],
    )


def _common_seeds(inputs: dict) -> list[int]:
    per_method = {m: set(seed_paths(inputs[m])) for m in policy_methods(inputs)}
    seeds = set.intersection(*per_method.values())
    if not seeds or any(s != seeds for s in per_method.values()):
        raise ValueError(f"evaluate: the checkpoints' training seeds differ: {per_method}")
    return sorted(seeds)


def learning_curve(suite, envs, inputs, demos: Demos, seeds, params, finals) -> dict:
    """Mean metric per snapshot step and method on the first ``curve_tasks`` tasks."""
    subset = np.arange(min(params.curve_tasks, len(demos)))
    small = demos.subset(subset)
    curve: dict[str, dict] = {}
    for method in policy_methods(inputs):
        by_step: dict[int, list[float]] = {}
        for seed in seeds:
            for step, path in snapshot_paths(seed_paths(inputs[method])[seed]).items():
                policies = {method: load_policy(path, method, resolve_device(params.device))}
                if method == "wtl":  # pi_II snapshots re-try after the final pi_I's trial
                    policies["wtl_trial"] = finals[seed]["wtl_trial"]
                result = run_meta_test(
                    suite, envs, small, policies, params.seed, include_expert=False
                )
                by_step.setdefault(step, []).extend(_metric(suite, result, method))
        curve[method] = {
            str(step): summary(np.array(v), suite.metric, len(subset), len(seeds))
            for step, v in sorted(by_step.items())
        }
    return curve


def _metric(suite, result, method) -> list[float]:
    values = result.returns(method) if suite.metric == "return" else result.successes(method)
    return [float(v) for v in values]


@stage(
    "evaluate",
    params=EvaluateParams,
    output="dataset",
    inputs=("demos", "bc", "mil", "wtl_trial", "wtl"),
    optional_inputs=OPTIONAL_METHODS,
)
def evaluate(params: EvaluateParams, ctx) -> None:
    seeds = _common_seeds(ctx.inputs)
    finals = {s: {} for s in seeds}
    methods = policy_methods(ctx.inputs)
    for method in methods:
        for seed, policy in load_seeds(ctx.inputs[method], method, params.device).items():
            finals[seed][method] = policy
    vision = any(p.config.uses_images for f in finals.values() for p in f.values())
    bank = load_episode_bank(ctx.inputs["demos"], extra=("task_id",), images=vision)
    suite = get_suite(bank.header["env_id"])
    demos = meta_test_demos(bank, params.split, params.n_tasks)
    envs = make_vector_env(
        suite.env_id, min(params.batch_envs, len(demos)), **image_observations(vision)
    )
    bar = ctx.progress(len(demos) * (1 + len(methods) * len(seeds)), "meta-test", unit="ep")
    results = {}
    for i, seed in enumerate(seeds):
        results[seed] = run_meta_test(
            suite,
            envs,
            demos,
            finals[seed],
            params.seed,
            include_expert=(i == 0),
            on_batch=bar.update,
        )
    curve = learning_curve(suite, envs, ctx.inputs, demos, seeds, params, finals)
    envs.close()

    # -- the rollouts dataset: every episode, trials before the re-trials that used them ----
    features = suite.features(ROLLOUT_FEATURES, images=vision)
    writer = episode_writer(ctx.output, f"wtl/{ctx.stage}", suite, features, vision)
    records = {
        int(t): TaskRecord(int(t), params.split, f, "")
        for t, f in zip(demos.task_ids, demos.facts, strict=True)
    }
    descriptions = {t.task_id: t.description for t in bank.tasks}
    for record in records.values():
        record.description = descriptions[record.task_id]
    runs = [(-1, "expert", results[seeds[0]])] + [
        (seed, method, results[seed]) for seed in seeds for method in methods
    ]
    trial_index: dict[tuple[int, int], int] = {}
    for seed, method, result in runs:
        for i, episode in enumerate(result.episodes[method]):
            task_id = int(demos.task_ids[i])
            if method == "wtl_trial":
                trial_index[(seed, i)] = writer.num_episodes
            n = episode.length
            extra = {
                "method": METHODS.index(method),
                "phase": PHASES.index(PHASE_OF[method]),
                "policy_seed": seed,
                "cond_episode_index": int(demos.source_episodes[i]),
                "trial_episode_index": trial_index.get((seed, i), -1) if method == "wtl" else -1,
            }
            frames = suite.episode_frames(
                episode,
                records[task_id],
                0,
                **{k: constant_column(v, n, np.int64) for k, v in extra.items()},
                episode_return=constant_column(episode.ret, n, np.float32),
            )
            records[task_id].episodes.append(writer.num_episodes)
            writer.add_episode(frames, records[task_id].description)
    ordered = list(records.values())
    writer.finalize(splits=split_ranges(ordered))
    write_tasks(ctx.output, suite.env_id, ordered, kind="evaluation_rollouts", methods=METHODS)

    # -- results: metric per method over tasks x seeds, overall and per task group ----------
    n_tasks = len(demos)
    groups = np.array([suite.group_of(f) for f in demos.facts])
    table = {}
    for method in (*methods, "expert"):
        method_seeds = [seeds[0]] if method == "expert" else seeds
        values = np.concatenate([_metric(suite, results[s], method) for s in method_seeds])
        per_seed = {
            str(s): float(np.mean(_metric(suite, results[s], method))) for s in method_seeds
        }
        success = np.concatenate([results[s].successes(method) for s in method_seeds])
        in_group = np.tile(groups, len(method_seeds))
        per_group = {
            g: summary(
                values[in_group == g], suite.metric, int((groups == g).sum()), len(method_seeds)
            )
            for g in sorted(set(groups))
        }
        table[method] = summary(
            values,
            suite.metric,
            n_tasks,
            len(method_seeds),
            per_seed=per_seed,
            success_rate=float(success.mean()),
            **{f"per_{suite.group_name}": per_group},
        )
    rollouts = DatasetView.open(ctx.output)  # read once: the matrix and the recording
    labels, counts, _ = outcome_matrix(rollouts)
    matrix = {
        "rows": "phase I (trial, pi_I)",
        "columns": "phase II (re-trial, pi_II)",
        "labels": list(labels),
        "counts": counts.tolist(),
    }
    name = suite.vision_name if vision else suite.name  # gripper_vision / gripper_state
    body = {name: table, "curves": {name: curve}, "outcome_matrices": {name: matrix}}
    (ctx.output / "meta" / RESULTS_FILE).write_text(json.dumps(body, indent=2) + "\n")
    if suite.metric == "success_rate":
        group_bars_plot(
            table,
            suite.group_name,
            ctx.output / "figure6.png",
            title=f"{name}: {params.split} success rate (95% CI over tasks x seeds)",
        )
    learning_curve_plot(
        curve,
        table,
        suite.metric,
        ctx.output / "figure4.png",
        title=f"{name}: {params.split} {suite.metric} after one demo (+ one trial)",
    )
    if params.summary_recording:
        write_summary_recording(rollouts, ctx.output / SUMMARY_RECORDING)
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title=f"Watch-Try-Learn meta-test rollouts ({suite.env_id})",
        description=(
            f"Every episode of the meta-test protocol (paper Algorithm 2) on {n_tasks} held-out "
            f"{params.split} tasks, for {len(seeds)} training seed(s): for each task one "
            "demonstration, WTL's trial with pi_I (phase `trial`), its re-trial with pi_II "
            "(phase `retrial`), and one episode each of BC, MIL and the scripted expert. "
            "Results are in `meta/wtl_results.json`, the learning curve in `figure4.png`."
            + (
                f" `{SUMMARY_RECORDING}` is the WTL outcome matrix for the rerun viewer."
                if params.summary_recording
                else ""
            )
        ),
        lineage=ctx.lineage,
        feature_docs={**suite.feature_docs, **ROLLOUT_DOCS},
        summary={
            f"{m} mean {suite.metric}": f"{table[m]['mean']:.3f} "
            f"[{table[m]['ci95'][0]:.3f}, {table[m]['ci95'][1]:.3f}]"
            for m in table
        },
        tags=["evaluation"],
    )
