"""Meta-training stages: BC, MIL and the WTL trial policy from demos; pi_II from trials too.

The loop is the whole algorithm: sample a batch of tasks (pipeline.meta_batches), Adam step on
the policy's loss, log. One checkpoint per training seed, in ``seed_<s>/`` (LeRobot's
``save_pretrained``: config.json + model.safetensors), with snapshots for the learning curve.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import torch

from pipeline.checkpoints import resolve_device
from pipeline.episode_bank import EpisodeBank, load_episode_bank
from pipeline.meta_batches import ImitationSampler, RetrialSampler
from pipeline.methods import method, trained_by
from pipeline.registry import stage
from pipeline.rollout import make_vector_env
from pipeline.seeds import small_seed, stream_rng
from pipeline.typecheck import (
    Above,
    Count,
    Device,
    FieldError,
    Positive,
    Seeds,
    check_fields,
)
from policies.contextual.configuration_contextual import (
    ACTION_KEY,
    RELATIVE_ACTION_STATS,
    STATE_KEY,
)
from policies.contextual.context import to_tensors
from policies.factory import get_policy_class, make_policy, user_config_fields

# policy config fields the stage sets itself: the env's action box and the learning rate
STAGE_SET_FIELDS = {"action_low", "action_high", "optimizer_lr"}


@dataclass
class TrainParams:
    policy: str = "mil"  # the method trained (pipeline.methods)
    steps: Positive = 2000
    batch_tasks: Positive = 100
    lr: Annotated[float, Above(0)] = 1e-3
    lr_schedule: Literal["constant", "cosine"] = "constant"  # cosine: decays to 0 over the run
    seeds: Seeds = field(default_factory=lambda: [0])
    snapshots: Count = 5  # evenly spaced checkpoints for the learning curve (0: final only)
    target_steps: Count = 0  # imitation steps per target demo (0: the policy's subsample U)
    log_every: Positive = 50
    device: Device = "auto"  # auto: cuda when present, else cpu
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


def train(
    params: TrainParams,
    ctx,
    make_sampler,
    bank: EpisodeBank,
    stats: dict,
):
    device = resolve_device(params.device)
    bar = ctx.progress(params.steps * len(params.seeds), f"{params.policy} train", unit="step")
    summary = {"policy": params.policy, "device": device, "seeds": {}}
    bounds = action_bounds(bank.header["env_id"])  # the same for every seed: read the env once
    for seed in params.seeds:
        torch.manual_seed(small_seed("training", seed))
        rng = stream_rng("training", seed)
        policy = make_policy(
            method(params.policy).policy_type,
            bank.states.shape[-1],
            bank.actions.shape[-1],
            stats,
            device=device,
            optimizer_lr=params.lr,
            **{**bounds, **params.policy_config},
        )
        sampler = make_sampler(policy.config, seed)
        optimizer = torch.optim.Adam(policy.parameters(), lr=params.lr)
        schedule = (
            torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, params.steps)
            if params.lr_schedule == "cosine"
            else None
        )
        out = seed_dir(ctx.output, seed)
        out.mkdir(parents=True)
        keep = set(snapshot_steps(params.steps, params.snapshots))
        log_rows, started, window = [], time.perf_counter(), []
        for step in range(1, params.steps + 1):
            batch = to_tensors(sampler.sample(params.batch_tasks, rng), device)
            loss, logged = policy(batch)  # logged["loss"]: a float, as LeRobot's policies log
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 10.0)
            optimizer.step()
            if schedule is not None:
                schedule.step()
            window.append(logged["loss"])  # (a second float(loss) would sync a GPU again)
            if step % params.log_every == 0 or step == params.steps:
                elapsed = time.perf_counter() - started
                row = {"step": step, "loss": float(np.mean(window))}
                log_rows.append(row)
                bar.set_postfix(
                    seed=seed, loss=f"{row['loss']:.4f}", steps_s=f"{step / elapsed:.0f}"
                )
                window = []
            if step in keep and step != params.steps:
                policy.save_pretrained(out / "snapshots" / f"step_{step:07d}")
            bar.update(1)
        policy.save_pretrained(out)
        if params.steps in keep:
            policy.save_pretrained(out / "snapshots" / f"step_{params.steps:07d}")
        with open(out / "train_log.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(log_rows[0]))
            writer.writeheader()
            writer.writerows(log_rows)
        summary["seeds"][str(seed)] = {"final_loss": log_rows[-1]["loss"]}
        wall = time.perf_counter() - started
        ctx.timings[f"seed_{seed}"] = {
            "wall_s": round(wall, 3),
            "steps_per_s": round(params.steps / wall, 1),
        }
    (Path(ctx.output) / "training.json").write_text(json.dumps(summary, indent=2) + "\n")


@stage("train_policy", params=ImitationParams, output="checkpoint", inputs=("demos",))
def train_policy(params: ImitationParams, ctx) -> None:
    images = bool(params.policy_config.get("image_key"))
    bank = load_episode_bank(ctx.inputs["demos"], extra=("task_id",), images=images)
    train(
        params,
        ctx,
        lambda config, _seed: ImitationSampler(
            bank, config, target_steps=params.target_steps or None
        ),
        bank,
        normalisation_stats(bank, params.policy_config),
    )


@stage("train_retrial", params=RetrialParams, output="checkpoint", inputs=("demos", "trials"))
def train_retrial(params: RetrialParams, ctx) -> None:
    images = bool(params.policy_config.get("image_key"))
    demos = load_episode_bank(ctx.inputs["demos"], extra=("task_id",), images=images)
    trials = load_episode_bank(
        ctx.inputs["trials"], extra=("task_id", "cond_episode_index", "policy_seed"), images=images
    )
    missing = set(params.seeds) - set(int(s) for s in np.unique(trials.columns["policy_seed"]))
    if missing:
        raise ValueError(
            f"train_retrial.seeds: no trials of trial-policy seed(s) {sorted(missing)}; "
            "pi_II seed s trains on the trials of pi_I seed s"
        )
    train(
        params,
        ctx,
        lambda config, seed: RetrialSampler(
            demos, trials, config, seed, target_steps=params.target_steps or None
        ),
        demos,
        normalisation_stats(demos, params.policy_config),
    )
