"""`wtl eval`: evaluate saved policies on meta-test tasks, lerobot-eval style.

    wtl eval --policy.path=DIR [--policy.trial_path=DIR] --env.type=reacher \\
        --eval.n_episodes=N --output_dir=DIR [--seed=S] [--eval.videos=K] [--demos.root=DIR]

DIR is a policy checkpoint (config.json + model.safetensors) or a training stage's output
(every ``seed_*/`` in it is evaluated). A WTL re-trial policy (``wtl_retrial``) needs its trial
policy in ``--policy.trial_path``: each episode is then Algorithm 2 (demo, trial, re-trial).
Demonstrations come from the scripted expert on fresh tasks, or from the meta-test split of a
demos dataset (``--demos.root``). Writes ``eval_info.json`` in lerobot-eval's shape and, with
``--eval.videos=K``, MP4s of the first K tasks. Runs the same code as the
``meta_test_rollouts`` stage. ``--policy.path`` may also be a hub model id (``org/name``),
downloaded with huggingface_hub (``HF_ENDPOINT``, ``HF_TOKEN`` as usual). Flags and JSON keys
beside lerobot-eval's: ``docs/eval.md``.
"""

from __future__ import annotations

import datetime as dt
import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import draccus
import numpy as np

from pipeline.checkpoints import resolve_device, seed_paths
from pipeline.keypoint_encoder import dataset_env, dataset_envs
from pipeline.meta_test import (
    Demos,
    pad_episodes,
    policy_act_fn,
    protocol_seeds,
    record_demos,
    run_meta_test,
)
from pipeline.methods import BY_NAME, BY_POLICY_TYPE
from pipeline.seeds import stream_rng
from pipeline.suites import get_suite, suite_names
from pipeline.tasks import read_tasks
from policies.factory import PolicyLoadError, checkpoint_type, load_policy


@dataclass
class PolicyArgs:
    # a checkpoint dir, a training stage's output (every seed_*/), or a hub model id
    path: str | None = None
    # the WTL trial policy, for a re-trial policy (dir or hub id, as --policy.path)
    trial_path: str | None = None
    device: str = "auto"  # cuda, cpu, ... ; auto: the GPU when present


@dataclass
class EnvArgs:
    type: str = "reacher"  # a suite: reacher, gripper or metaworld (or wtl_reacher, ...)


@dataclass
class EvalArgs:
    n_episodes: int = 50  # meta-test tasks (one final episode per task and seed)
    batch_size: int = 0  # envs stepped together (0: all episodes, at most 500)
    videos: int = 0  # record MP4s of the first K tasks


@dataclass
class DemosArgs:
    root: str | None = None  # a demos dataset whose meta-test demos to use


@dataclass
class EvalCommandConfig:
    policy: PolicyArgs = field(default_factory=PolicyArgs)
    env: EnvArgs = field(default_factory=EnvArgs)
    eval: EvalArgs = field(default_factory=EvalArgs)
    demos: DemosArgs = field(default_factory=DemosArgs)
    # default: outputs/eval/<date>/<time>_<env>_<policy type>, as lerobot-eval's
    output_dir: str | None = None
    seed: int = 1000  # the seed of the tasks, demos and episodes


class EvalInputError(ValueError):
    pass


HUB_ID = re.compile(r"[\w.-]+/[\w.-]+")


def local_policy_path(path: str, flag: str) -> Path:
    """``path`` itself, or the snapshot of the hub model ``path`` names (org/name)."""
    if Path(path).exists() or not HUB_ID.fullmatch(path):
        return Path(path)
    from huggingface_hub import snapshot_download
    from huggingface_hub.errors import HfHubHTTPError, OfflineModeIsEnabled

    try:
        return Path(snapshot_download(repo_id=path))
    except (HfHubHTTPError, OfflineModeIsEnabled, OSError) as err:
        message = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise EvalInputError(
            f"{flag}={path}: no such directory, and not on the hub: {message}"
        ) from None


def _policy_dirs(path: str | None, flag: str) -> dict[int, Path]:
    if not path:
        raise EvalInputError(f"{flag} is required")
    try:
        return seed_paths(local_policy_path(path, flag))
    except (PolicyLoadError, FileNotFoundError, NotADirectoryError) as err:
        raise EvalInputError(f"{flag}={path}: {err}") from None


def load_eval_policies(cfg: EvalCommandConfig) -> tuple[str, dict[int, dict]]:
    """(method, {seed: {method: policy}}) with every check a user needs."""
    main = _policy_dirs(cfg.policy.path, "--policy.path")
    kinds = {checkpoint_type(p) for p in main.values()}
    if len(kinds) != 1:
        raise EvalInputError(f"--policy.path={cfg.policy.path}: mixed policy types {kinds}")
    policy_type = kinds.pop()
    if policy_type not in BY_POLICY_TYPE:
        raise EvalInputError(
            f"--policy.path={cfg.policy.path}: a {policy_type!r} checkpoint; `wtl eval` "
            f"evaluates {sorted(BY_POLICY_TYPE)}"
        )
    name = BY_POLICY_TYPE[policy_type].name
    device = resolve_device(cfg.policy.device)
    per_seed = {s: {name: load_policy(p, policy_type, device)} for s, p in main.items()}
    needs = BY_POLICY_TYPE[policy_type].needs
    if needs:
        trial = _policy_dirs(cfg.policy.trial_path, "--policy.trial_path (the WTL trial policy)")
        for seed in per_seed:
            path = trial.get(seed, trial[min(trial)])
            try:
                per_seed[seed][needs] = load_policy(path, BY_NAME[needs].policy_type, device)
            except PolicyLoadError as err:
                raise EvalInputError(f"--policy.trial_path: {err}") from None
    elif cfg.policy.trial_path:
        raise EvalInputError(
            f"--policy.trial_path is only for a WTL re-trial policy; --policy.path is {name}"
        )
    return name, per_seed


def _check_features(policies: dict[int, dict], demos: Demos, where: str) -> None:
    state_dim = demos.episodes.states.shape[-1]
    for seed, by_method in policies.items():
        for method, policy in by_method.items():
            if policy.config.state_dim != state_dim:
                raise EvalInputError(
                    f"{where}: observation.state has {state_dim} dims but the {method} policy "
                    f"(seed {seed}) takes {policy.config.state_dim}"
                )


def make_demos(cfg: EvalCommandConfig, suite, envs) -> Demos:
    n = cfg.eval.n_episodes
    if cfg.demos.root:
        from pipeline.episode_bank import load_episode_bank
        from pipeline.stages.meta_test_rollouts import conditioning_demos

        bank = load_episode_bank(Path(cfg.demos.root), extra=("task_id",))
        if bank.header.get("env_id") != suite.env_id:
            raise EvalInputError(
                f"--demos.root={cfg.demos.root}: a dataset of {bank.header.get('env_id')}, "
                f"not of --env.type={cfg.env.type} ({suite.env_id})"
            )
        return conditioning_demos(bank, "meta_test", n)
    rng = stream_rng("tasks", cfg.seed)
    facts = [suite.sample_task(rng) for _ in range(n)]
    return record_demos(suite, envs, facts, np.arange(n), cfg.seed)


def demos_header(cfg: EvalCommandConfig, suite) -> dict:
    """The task table header of ``--demos.root`` (what env its tasks run in, and a keypoint
    encoder where its episodes carry keypoints); without one, the suite's env."""
    if not cfg.demos.root:
        return {"env_id": suite.env_id}
    try:
        return read_tasks(Path(cfg.demos.root))[0]
    except FileNotFoundError as err:
        raise EvalInputError(f"--demos.root={cfg.demos.root}: {err}") from None


def evaluate_policies(cfg: EvalCommandConfig) -> dict:
    try:  # lerobot-eval's env type names (our LeRobot env plugin's) name the same suites
        suite = get_suite(cfg.env.type.removeprefix("wtl_"))
    except ValueError:
        raise EvalInputError(
            f"--env.type={cfg.env.type}: unknown; known: {suite_names()}"
        ) from None
    if cfg.eval.n_episodes < 1:
        raise EvalInputError("--eval.n_episodes must be at least 1")
    method, policies = load_eval_policies(cfg)
    started = time.perf_counter()
    width = cfg.eval.batch_size or min(cfg.eval.n_episodes, 500)
    header = demos_header(cfg, suite)
    envs = dataset_envs(cfg.demos.root or None, header, width)  # keypoints: the camera env
    demos = make_demos(cfg, suite, envs)
    _check_features(policies, demos, cfg.demos.root or f"--env.type={cfg.env.type}")
    seeds = protocol_seeds(cfg.seed, demos.task_ids)
    results = {
        seed: run_meta_test(suite, envs, demos, by_method, seeds, include_expert=False)
        for seed, by_method in policies.items()
    }
    envs.close()
    elapsed = time.perf_counter() - started
    if not cfg.output_dir:  # dated, so one run never overwrites another
        now = dt.datetime.now()
        policy_type = BY_NAME[method].policy_type
        cfg.output_dir = f"outputs/eval/{now:%Y-%m-%d}/{now:%H-%M-%S}_{cfg.env.type}_{policy_type}"
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    videos = record_videos(cfg, suite, demos, policies, results, method, out)
    info = eval_info(suite, demos, results, method, elapsed, videos)
    if method == "wtl":
        trial_info = eval_info(suite, demos, results, "wtl_trial", elapsed, {})
        info["wtl"] = {"phase": "retrial", "trial_overall": trial_info["overall"]}
    (out / "eval_info.json").write_text(json.dumps(info, indent=2) + "\n")
    return info


def eval_info(suite, demos: Demos, results: dict, method: str, elapsed: float, videos) -> dict:
    """lerobot-eval's eval_info.json: per_task, per_group, overall."""
    per_task, groups = [], {}
    for i, task_id in enumerate(demos.task_ids):
        episodes = [results[s].episodes[method][i] for s in results]
        group = suite.group_of(demos.facts[i])
        metrics = {
            "sum_rewards": [e.ret for e in episodes],
            "max_rewards": [float(e.rewards.max()) for e in episodes],
            "successes": [bool(e.success) for e in episodes],
            "video_paths": videos.get(i, []),
            "predicted_video_paths": [],  # lerobot's key for world-model policies: none here
        }
        per_task.append({"task_group": group, "task_id": int(task_id), "metrics": metrics})
        groups.setdefault(group, []).append(metrics)
    per_group = {g: _aggregate(rows, elapsed) for g, rows in sorted(groups.items())}
    overall = _aggregate([t["metrics"] for t in per_task], elapsed)
    overall["eval_s"] = elapsed
    overall["eval_ep_s"] = elapsed / max(overall["n_episodes"], 1)
    return {
        "per_task": per_task,
        "per_group": per_group,
        "overall": overall,
        "method": method,
        "n_seeds": len(results),
    }


def _aggregate(rows: list[dict], elapsed: float) -> dict:
    sums = [v for r in rows for v in r["sum_rewards"]]
    maxes = [v for r in rows for v in r["max_rewards"]]
    successes = [v for r in rows for v in r["successes"]]
    return {
        "avg_sum_reward": float(np.mean(sums)),
        "avg_max_reward": float(np.mean(maxes)),
        "pc_success": 100.0 * float(np.mean(successes)),
        "n_episodes": len(sums),
        "video_paths": [p for r in rows for p in r["video_paths"]],
        "predicted_video_paths": [],
    }


def record_videos(cfg, suite, demos, policies, results, method, out: Path) -> dict[int, list]:
    """Re-play the first K tasks' final episodes (first seed) in a rendering env."""
    if cfg.eval.videos <= 0:
        return {}
    from lerobot.utils.io_utils import write_video

    seed = min(policies)
    env = dataset_env(cfg.demos.root or None, demos_header(cfg, suite), render_mode="rgb_array")
    video_dir = out / "videos"
    video_dir.mkdir(exist_ok=True)
    trials = None
    if method == "wtl":
        trials = pad_episodes(results[seed].episodes["wtl_trial"], suite.policy_view)
    final_seeds = protocol_seeds(cfg.seed, demos.task_ids).final
    paths: dict[int, list] = {}
    for i in range(min(cfg.eval.videos, len(demos))):
        act = policy_act_fn(
            policies[seed][method], demos.episodes, np.array([i]), trials, sample=False
        )
        task = suite.task_from_facts(demos.facts[i])
        obs, _ = env.reset(seed=final_seeds[i], options={"task": task})
        frames = [env.render()]
        for t in range(suite.max_steps):
            obs, _, terminated, truncated, _ = env.step(act(obs[None], t)[0])
            frames.append(env.render())
            if terminated or truncated:
                break
        path = video_dir / f"task_{int(demos.task_ids[i]):05d}_{method}.mp4"
        write_video(path, frames, suite.fps)
        paths[i] = [str(path)]
    env.close()
    return paths


def main(argv: list[str]) -> int:
    cfg = draccus.parse(config_class=EvalCommandConfig, args=argv)
    info = evaluate_policies(cfg)
    overall = info["overall"]
    print(
        f"{info['method']}: {overall['n_episodes']} episodes, avg_sum_reward "
        f"{overall['avg_sum_reward']:.3f}, pc_success {overall['pc_success']:.1f}% "
        f"-> {Path(cfg.output_dir) / 'eval_info.json'}"
    )
    return 0
