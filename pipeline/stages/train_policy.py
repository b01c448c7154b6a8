"""Meta-training stages: BC, MIL and the WTL trial policy from demos; pi_II from trials too.

The loop is the whole algorithm: sample a batch of tasks (pipeline.meta_batches), Adam step on
the policy's loss (AdamW with ``weight_decay``), log. One checkpoint per training seed, in
``seed_<s>/`` (LeRobot's ``save_pretrained``: config.json + model.safetensors), with snapshots
for the learning curve: the weights as trained, or with ``ema_decay`` their moving average
(torch's ``AveragedModel``).
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import torch
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from pipeline.checkpoints import resolve_device, seed_paths
from pipeline.data_parallel import SINGLE_PROCESS, DataParallel, launch
from pipeline.episode_bank import EpisodeBank, load_episode_bank
from pipeline.meta_batches import ImitationSampler, RetrialSampler
from pipeline.methods import method, trained_by
from pipeline.registry import stage
from pipeline.rollout import make_vector_env
from pipeline.seeds import small_seed, stream_rng
from pipeline.tasks import read_tasks
from pipeline.typecheck import (
    Above,
    AtLeast,
    Count,
    Device,
    FieldError,
    Positive,
    Seeds,
    check_fields,
)
from pipeline.workers import map_jobs
from policies.contextual.configuration_contextual import (
    ACTION_KEY,
    RELATIVE_ACTION_STATS,
    STATE_KEY,
)
from policies.contextual.context import to_tensors
from policies.contextual.warm_start import warm_start
from policies.factory import get_policy_class, load_policy, make_policy, user_config_fields

# seeds train in processes of their own (ctx.processes > 1) only from this many steps: below,
# a process's start (~10 s of imports) costs more than the second core saves
SPLIT_MIN_STEPS = 1000
# policy config fields the stage sets itself: the env's action box and the learning rate
STAGE_SET_FIELDS = {"action_low", "action_high", "optimizer_lr"}


@dataclass
class TrainParams:
    policy: str = "mil"  # the method trained (pipeline.methods)
    steps: Positive = 2000
    batch_tasks: Positive = 100
    lr: Annotated[float, Above(0)] = 1e-3
    lr_schedule: Literal["constant", "cosine"] = "constant"  # cosine: decays to 0 over the run
    # AdamW's decoupled weight decay (0: plain Adam, as the paper)
    weight_decay: Annotated[float, AtLeast(0)] = 0.0
    # the checkpoints saved are an exponential moving average of the weights with this decay
    # per step (0: the weights as trained, as the paper)
    ema_decay: Annotated[float, AtLeast(0)] = 0.0
    seeds: Seeds = field(default_factory=lambda: [0])
    snapshots: Count = 5  # evenly spaced checkpoints for the learning curve (0: final only)
    target_steps: Count = 0  # imitation steps per target demo (0: the policy's subsample U)
    log_every: Positive = 50
    device: Device = "auto"  # auto: cuda when present, else cpu
    # processes per seed under accelerate launch (DDP: each takes batch_tasks / N of a
    # step's tasks; the global batch, lr and seeds are the same for any N: data_parallel.py)
    data_parallel: Positive = 1
    policy_config: dict[str, Any] = field(default_factory=dict)  # e.g. {head: mdn}

    def __post_init__(self) -> None:
        """``policy_config`` is the policy's own config: its keys, types and values are
        checked here, so stages.yaml's loader refuses a typo before anything runs."""
        policy_type = method(self.policy).policy_type
        config_class = get_policy_class(policy_type).config_class
        allowed = user_config_fields(policy_type) - STAGE_SET_FIELDS
        try:
            check_fields(self.policy_config, config_class, allowed, f"policy {policy_type!r}")
            config_class(device="cpu", **self.policy_config)
        except FieldError as err:
            raise FieldError(f"policy_config.{err.key}", err.message) from None
        except ValueError as err:
            raise FieldError("policy_config", str(err)) from None
        if self.ema_decay >= 1:
            raise FieldError("ema_decay", f"must be below 1 (1 never moves), got {self.ema_decay}")
        if self.batch_tasks % self.data_parallel:
            raise FieldError(
                "data_parallel",
                f"{self.data_parallel} processes cannot split batch_tasks {self.batch_tasks} "
                "evenly (the global batch stays batch_tasks)",
            )


@dataclass
class ImitationParams(TrainParams):
    policy: Literal[trained_by("train_policy")] = "mil"


@dataclass
class RetrialParams(TrainParams):
    policy: Literal[trained_by("train_retrial")] = "wtl"


def seed_dir(root: Path, seed: int) -> Path:
    return Path(root) / f"seed_{seed}"


def snapshot_steps(steps: int, snapshots: int) -> list[int]:
    if snapshots <= 0:
        return []
    return sorted({max(1, round(steps * (i + 1) / snapshots)) for i in range(snapshots)})


def normalisation_stats(bank: EpisodeBank, policy_config: dict) -> dict:
    """Mean and std of the meta-train demonstrations' states and actions (never of meta_val
    or meta-test episodes), and of the actions relative to the state when the policy predicts
    some action dims as offsets (``relative_action_dims``)."""
    train = np.array([e for t in bank.tasks_in("meta_train") for e in t.episodes])
    if len(train) == 0:
        raise ValueError("no meta_train demonstrations to take normalisation statistics from")
    valid = np.arange(bank.states.shape[1])[None, :] < bank.lengths[train, None]
    states = bank.states[train][valid].astype(np.float64)
    actions = bank.actions[train][valid].astype(np.float64)

    def moments(values: np.ndarray) -> dict[str, list[float]]:
        return {"mean": values.mean(0).tolist(), "std": values.std(0).tolist()}

    stats = {STATE_KEY: moments(states), ACTION_KEY: moments(actions)}
    dims = list(policy_config.get("relative_action_dims", []))
    if dims:
        relative = actions.copy()
        relative[:, dims] -= states[:, dims]
        stats[RELATIVE_ACTION_STATS] = moments(relative)
    return stats


def action_bounds(env_id: str) -> dict[str, list[float]]:
    """The env's action box, which the policy clamps its actions to."""
    env = make_vector_env(env_id, 1)
    try:
        low, high = env.single_action_space.low, env.single_action_space.high
    finally:
        env.close()
    return {"action_low": low.tolist(), "action_high": high.tolist()}


@dataclass
class TrainingData:
    """What every seed of a training stage trains on, loaded once per process."""

    bank: EpisodeBank  # the demonstrations (their shapes, env and normalisation)
    make_sampler: Callable[[Any, int], Any]  # (policy config, seed) -> batch sampler
    stats: dict
    init: Path | None = None  # a checkpoint stage whose seed s starts seed s (warm_start)


def _imitation_data(params: TrainParams, inputs: dict[str, Path]) -> TrainingData:
    images = bool(params.policy_config.get("image_key"))
    bank = load_episode_bank(inputs["demos"], extra=("task_id",), images=images)
    return TrainingData(
        bank,
        lambda config, _seed: ImitationSampler(
            bank, config, target_steps=params.target_steps or None
        ),
        normalisation_stats(bank, params.policy_config),
    )


def _retrial_data(params: TrainParams, inputs: dict[str, Path]) -> TrainingData:
    images = bool(params.policy_config.get("image_key"))
    demos = load_episode_bank(inputs["demos"], extra=("task_id",), images=images)
    trials = load_episode_bank(
        inputs["trials"], extra=("task_id", "cond_episode_index", "policy_seed"), images=images
    )
    missing = set(params.seeds) - set(int(s) for s in np.unique(trials.columns["policy_seed"]))
    if missing:
        raise ValueError(
            f"train_retrial.seeds: no trials of trial-policy seed(s) {sorted(missing)}; "
            "pi_II seed s trains on the trials of pi_I seed s"
        )
    return TrainingData(
        demos,
        lambda config, seed: RetrialSampler(
            demos, trials, config, seed, target_steps=params.target_steps or None
        ),
        normalisation_stats(demos, params.policy_config),
        inputs.get("init"),
    )


def _init_weights(root: Path, seed: int, device: str):
    """Seed ``seed`` of the ``init`` input's checkpoints, which that seed starts from."""
    paths = seed_paths(root)
    if seed not in paths:
        raise ValueError(
            f"train_retrial.init: {root} has no seed {seed} (it has {sorted(paths)}); "
            "pi_II seed s starts from seed s of its init"
        )
    return load_policy(paths[seed], device=device)


_loaded: dict[tuple, TrainingData] = {}  # a seed process's data, kept for its next seed


def _train_seed_loading(load, params, inputs, bounds, output, seed, progress) -> dict:
    """``train_seed`` in a process of its own, which loads the stage's data first."""
    key = (load.__qualname__, tuple(sorted(inputs.items())))
    if key not in _loaded:
        _loaded.clear()
        _loaded[key] = load(params, inputs)
    return train_seed(params, _loaded[key], bounds, output, seed, progress)


def _train_seed_data_parallel(load, params, inputs, bounds, output, seed, parallel) -> dict:
    """``train_seed`` in one of ``accelerate launch``'s processes."""
    data = load(params, inputs)
    return train_seed(params, data, bounds, output, seed, lambda n, **_: None, parallel)


def train_seed(
    params: TrainParams,
    data: TrainingData,
    bounds: dict[str, list[float]],
    output: Path,
    seed: int,
    progress: Callable[..., None],
    parallel: DataParallel = SINGLE_PROCESS,
) -> dict:
    """One training seed, from its own seeded generators (so seeds can train in any order or
    side by side): ``seed_<s>/`` with the final checkpoint, snapshots and the loss log.
    ``parallel``: this process's share of each step (data_parallel.py). Returns its final
    loss and timing."""
    device = parallel.device or resolve_device(params.device)
    torch.manual_seed(small_seed("training", seed))
    rng = stream_rng("training", seed)
    policy = make_policy(
        method(params.policy).policy_type,
        data.bank.states.shape[-1],
        data.bank.actions.shape[-1],
        data.stats,
        device=device,
        optimizer_lr=params.lr,
        **{**bounds, **params.policy_config},
    )
    if data.init is not None:  # after the fresh init, so the new parts start as without it
        warm_start(policy, _init_weights(data.init, seed, device))
    sampler = data.make_sampler(policy.config, seed)
    model = parallel.wrap(policy)  # what computes the loss (DDP-wrapped under accelerate)
    optimizer = (
        torch.optim.AdamW(policy.parameters(), lr=params.lr, weight_decay=params.weight_decay)
        if params.weight_decay
        else torch.optim.Adam(policy.parameters(), lr=params.lr)
    )
    # what is saved: the weights as trained, or their moving average (buffers, the
    # normalisers' fixed stats, are copied once)
    average = (
        AveragedModel(policy, multi_avg_fn=get_ema_multi_avg_fn(params.ema_decay))
        if params.ema_decay
        else None
    )
    saved = policy if average is None else average.module
    schedule = (
        torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, params.steps)
        if params.lr_schedule == "cosine"
        else None
    )
    out = seed_dir(output, seed)
    if parallel.is_main:
        out.mkdir(parents=True)
    keep = set(snapshot_steps(params.steps, params.snapshots))
    log_rows, started, window = [], time.perf_counter(), []
    for step in range(1, params.steps + 1):
        batch = to_tensors(parallel.shard(sampler.sample(params.batch_tasks, rng)), device)
        loss, logged = model(batch)  # logged["loss"]: a float, as LeRobot's policies log
        optimizer.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
        optimizer.step()
        if average is not None:
            average.update_parameters(policy)
        if schedule is not None:
            schedule.step()
        window.append(parallel.mean(logged["loss"]))  # (float(loss) would sync a GPU again)
        postfix = {}
        if step % params.log_every == 0 or step == params.steps:
            elapsed = time.perf_counter() - started
            row = {"step": step, "loss": float(np.mean(window))}
            log_rows.append(row)
            postfix = {
                "seed": seed,
                "loss": f"{row['loss']:.4f}",
                "steps_s": f"{step / elapsed:.0f}",
            }
            window = []
        if parallel.is_main and step in keep and step != params.steps:
            saved.save_pretrained(out / "snapshots" / f"step_{step:07d}")
        progress(1, **postfix)
    wall = time.perf_counter() - started
    if parallel.is_main:
        _save_seed(saved, out, params.steps in keep, params.steps, log_rows)
    return {
        "final_loss": log_rows[-1]["loss"],
        "timing": {"wall_s": round(wall, 3), "steps_per_s": round(params.steps / wall, 1)},
    }


def _save_seed(policy, out: Path, snapshot: bool, steps: int, log_rows: list[dict]) -> None:
    policy.save_pretrained(out)
    if snapshot:
        policy.save_pretrained(out / "snapshots" / f"step_{steps:07d}")
    with open(out / "train_log.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(log_rows[0]))
        writer.writeheader()
        writer.writerows(log_rows)


def train(params: TrainParams, ctx, load: Callable[[TrainParams, dict], TrainingData]) -> None:
    """Every seed of ``params.seeds``: here one after another, or side by side in up to twice
    ``ctx.processes`` processes (each seed's result is the same either way); with
    ``data_parallel`` N > 1, each seed in turn in N processes under accelerate launch."""
    bar = ctx.progress(params.steps * len(params.seeds), f"{params.policy} train", unit="step")

    def progress(n: int, **postfix) -> None:
        bar.update(n)
        if postfix:
            bar.set_postfix(**postfix)

    split = ctx.processes > 1 and len(params.seeds) > 1 and params.steps >= SPLIT_MIN_STEPS
    whole = not split and params.data_parallel == 1  # every seed here, in this process
    data = load(params, ctx.inputs) if whole else None
    header = data.bank.header if data else read_tasks(ctx.inputs["demos"])[0]
    bounds = action_bounds(header["env_id"])  # the same for every seed: read the env once
    if whole:
        results = [train_seed(params, data, bounds, ctx.output, s, progress) for s in params.seeds]
    elif params.data_parallel > 1:
        results, device = [], resolve_device(params.device)
        for s in params.seeds:
            args = (load, params, ctx.inputs, bounds, ctx.output, s)
            n, name = params.data_parallel, f"{ctx.stage} seed {s}"
            results.append(launch(_train_seed_data_parallel, args, n, device, ctx.output, name))
            progress(params.steps, seed=s)
    else:
        jobs = [(load, params, ctx.inputs, bounds, ctx.output, s) for s in params.seeds]
        results = map_jobs(_train_seed_loading, jobs, ctx.processes, progress)
    summary = {"policy": params.policy, "device": resolve_device(params.device), "seeds": {}}
    for seed, result in zip(params.seeds, results, strict=True):
        summary["seeds"][str(seed)] = {"final_loss": result["final_loss"]}
        ctx.timings[f"seed_{seed}"] = result["timing"]
    (Path(ctx.output) / "training.json").write_text(json.dumps(summary, indent=2) + "\n")


@stage("train_policy", params=ImitationParams, output="checkpoint", inputs=("demos",))
def train_policy(params: ImitationParams, ctx) -> None:
    train(params, ctx, _imitation_data)


@stage(
    "train_retrial",
    params=RetrialParams,
    output="checkpoint",
    inputs=("demos", "trials"),
    optional_inputs=("init",),
)
def train_retrial(params: RetrialParams, ctx) -> None:
    """pi_II; with an ``init`` input (pi_I's checkpoints, say), each seed starts from that
    input's weights of the same seed (``policies.contextual.warm_start``)."""
    train(params, ctx, _retrial_data)
