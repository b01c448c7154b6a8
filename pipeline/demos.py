"""Recording expert demonstrations into a dataset: shared by every suite's demos stage."""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.lerobot_io import episode_writer, merge_datasets
from pipeline.rollout import Episode, image_observations, make_vector_env, rollout_in_batches
from pipeline.seeds import stream_rng, stream_seed
from pipeline.suites import Suite, get_suite
from pipeline.tasks import SPLITS, TaskRecord, split_ranges, write_tasks
from pipeline.workers import map_jobs

MAX_RETRIES = 3  # a failed demonstration is re-recorded from a new reset seed, this often
RETRY_ENVS = 4
# demos are recorded in processes of their own (ctx.processes > 1) only from this many
# episodes: below, a process's start (~10 s of imports) costs more than the second core
# saves (a state episode takes ~5 ms, a camera one ~1 s)
SPLIT_MIN_EPISODES = 2000
SPLIT_MIN_CAMERA_EPISODES = 16


@dataclass(frozen=True)
class ExecutedNoise:
    """DART (Laskey et al. 2017): Gaussian noise of ``std`` on the action ``dims`` the expert's
    demonstrations of the ``splits`` tasks execute, while the recorded action stays the
    expert's own command in the state it saw. The demos then show the expert's way back from
    small deviations, executed and consistent with where it goes next; held-out splits
    (what policies are conditioned on at test time) are recorded as without it."""

    std: float
    dims: tuple[int, ...]
    splits: tuple[str, ...] = ("meta_train",)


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
    noise: ExecutedNoise | None = None,
) -> DemoRun:
    """Roll out ``suite``'s expert ``demos_per_task`` times per task and write the dataset.

    Demonstration k of a task runs in ``suite.demonstration_task(facts, k, rng)`` (``rng``:
    the ``demonstrator`` stream of (seed, task id, k)); its reset seed and the expert's habits
    come from the ``demo`` and ``demo_style`` streams of (seed, task id, k, attempt), attempt
    0 unless a failed demonstration is re-recorded; ``noise`` (if any) from the ``demo_noise``
    stream of the same keys. Episodes are written task by task, split by split (``tasks``'
    order within a split). Every episode depends on its own seeds only, so with
    ``ctx.processes`` > 1 they are recorded in pieces of whole batches side by side
    (``workers.map_jobs``), the same episodes: state-space pieces come back as arrays, camera
    pieces as datasets of their own that ``lerobot_io.merge_datasets`` joins.
    """
    if demos_per_task < 2:
        raise ValueError(f"{ctx.stage}.demos_per_task: meta-training needs at least 2 per task")
    # written split by split, so each split is one episode range in info.json (meta-train
    # tasks may come after the held-out ones in ``tasks``: the gripper's extra tasks do)
    in_split_order = sorted(tasks, key=lambda t: SPLITS.index(t.split))
    jobs = [(t, k) for t in in_split_order for k in range(demos_per_task)]
    episodes = _Episodes(
        [
            suite.demonstration_task(t.facts, k, stream_rng("demonstrator", seed, t.task_id, k))
            for t, k in jobs
        ],
        [(seed, t.task_id, k) for t, k in jobs],
        [noise.std if noise and t.split in noise.splits else 0.0 for t, _ in jobs],
        noise.dims if noise else (),
    )
    plan = _Plan(suite, jobs, episodes, min(batch_envs, len(jobs)), f"wtl/{ctx.stage}")
    bar = ctx.progress(len(jobs), "demos", unit="ep")
    update = lambda n, **_: bar.update(n)  # noqa: E731
    split_min = SPLIT_MIN_CAMERA_EPISODES if images else SPLIT_MIN_EPISODES
    pieces = None
    if ctx.processes > 1 and len(jobs) >= split_min:
        # camera pieces one per process: each holds a renderer and an encoder, and a
        # piece's episodes cost alike, so more pieces than cores would not even them out
        pieces = _pieces(len(jobs), plan.width, (1 if images else 2) * ctx.processes)
    for i, (record, _) in enumerate(jobs):  # episode i of the dataset is job i
        record.episodes.append(i)
    splits = split_ranges(tasks)
    if pieces and images:
        recorded = _camera_pieces(plan, pieces, ctx.processes, ctx.output, splits, update)
    else:
        recorded = _written(plan, pieces, ctx.processes, ctx.output, images, splits, update)
    successes: dict[str, list[bool]] = {split: [] for split in SPLITS}
    for index, succeeded, _again in recorded:
        for i, success in zip(index, succeeded, strict=True):
            successes[jobs[i][0].split].append(success)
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
    return DemoRun(rows, sum(again for *_, again in recorded))


@dataclass(frozen=True)
class _Episodes:
    """What ``_record`` records, episode by episode: the env task it runs in, its seed key
    (seed, task id, k) and the std of the noise it executes on ``noise_dims`` (0: none)."""

    env_tasks: list
    keys: list[tuple]
    noise_std: list[float]
    noise_dims: tuple[int, ...] = ()

    def __len__(self) -> int:
        return len(self.env_tasks)

    def __getitem__(self, s: slice) -> _Episodes:
        return _Episodes(self.env_tasks[s], self.keys[s], self.noise_std[s], self.noise_dims)


@dataclass(frozen=True)
class _Plan:
    """The episodes a demos stage records, job by job: its (task record, k) and what it runs
    (``_Episodes``); the batch width and the dataset's repo id."""

    suite: Suite
    jobs: list[tuple[TaskRecord, int]]
    episodes: _Episodes
    width: int
    repo_id: str

    def piece(self, p: range) -> _Episodes:
        return self.episodes[p.start : p.stop]


# what recording gives back, piece by piece (or batch by batch): the job indices it holds,
# each episode's success, and how many of them failed at first
Recorded = list[tuple[range, list[bool], int]]


def _written(
    plan: _Plan,
    pieces: list[range] | None,
    processes: int,
    output: Path,
    images: bool,
    splits: dict[str, str],
    update: Callable[..., None],
) -> Recorded:
    """The episodes written into one dataset at ``output`` as they come: batch by batch from
    this process, or (``pieces``) state-space pieces recorded side by side, back as arrays."""
    suite = plan.suite
    if pieces:
        args = [(suite.env_id, plan.piece(p), plan.width) for p in pieces]
        recorded = zip(pieces, map_jobs(_record_piece, args, processes, update), strict=True)
    else:
        batches = _record(suite.env_id, plan.episodes, plan.width, images, update)
        recorded = _numbered(batches)
    writer = episode_writer(output, plan.repo_id, suite, suite.features(images=images), images)
    outcomes = []
    for index, (episodes, again) in recorded:
        _write(writer, suite, [plan.jobs[i] for i in index], plan.piece(index).env_tasks, episodes)
        outcomes.append((index, [episode.success for episode in episodes], again))
    writer.finalize(splits=splits)
    return outcomes


def _camera_pieces(
    plan: _Plan,
    pieces: list[range],
    processes: int,
    output: Path,
    splits: dict[str, str],
    update: Callable[..., None],
) -> Recorded:
    """Camera episodes recorded in pieces side by side: too big to send back as arrays, each
    piece comes back as a dataset of its own, and LeRobot's aggregation joins them at
    ``output``."""
    args = [
        (plan.suite.env_id, plan.piece(p), plan.width, plan.jobs[p.start : p.stop], plan.repo_id)
        for p in pieces
    ]
    outcomes = []
    with tempfile.TemporaryDirectory(prefix="wtl-demo-pieces-") as tmp:
        roots = []
        made = map_jobs(_record_camera_piece, args, processes, update)
        for n, (piece, (files, succeeded, again)) in enumerate(zip(pieces, made, strict=True)):
            roots.append(_unpack(files, Path(tmp) / f"piece-{n:03d}"))
            outcomes.append((piece, succeeded, again))
        merge_datasets(roots, output, plan.repo_id, splits)
    return outcomes


def _pieces(n: int, width: int, count: int) -> list[range]:
    """``n`` episodes in up to ``count`` contiguous pieces of whole batches of ``width``."""
    batches = -(-n // width)
    per_piece = -(-batches // max(1, min(count, batches))) * width
    return [range(start, min(start + per_piece, n)) for start in range(0, n, per_piece)]


def _write(writer, suite: Suite, jobs: list[tuple], env_tasks: list, episodes: list) -> None:
    """Episodes into ``writer``, each with its (task record, k) job and the task it ran."""
    for (record, k), env_task, episode in zip(jobs, env_tasks, episodes, strict=True):
        frames = suite.episode_frames(episode, record, k, env_task=env_task)
        writer.add_episode(frames, record.description)


def _numbered(batches: Iterator[tuple[list[Episode], int]]) -> Iterator[tuple[range, tuple]]:
    """Each recorded batch with the range of job indices it holds."""
    start = 0
    for episodes, again in batches:
        yield range(start, start + len(episodes)), (episodes, again)
        start += len(episodes)


def _record_piece(
    env_id: str, piece: _Episodes, width: int, progress: Callable[..., None]
) -> tuple[list[Episode], int]:
    """A piece's state-space episodes, all of them, and how many failed at first."""
    episodes, retried = [], 0
    for batch, again in _record(env_id, piece, width, False, progress):
        episodes += batch
        retried += again
    return episodes, retried


def _record_camera_piece(
    env_id: str,
    piece: _Episodes,
    width: int,
    jobs: list[tuple[TaskRecord, int]],
    repo_id: str,
    progress: Callable[..., None],
) -> tuple[dict[str, bytes], list[bool], int]:
    """A piece's camera episodes written as a dataset of their own (videos encoded here, in
    this piece's process), returned as its files, so that it travels like any result (a Ray
    task may run on another machine); with each episode's success and how many failed at
    first."""
    suite = get_suite(env_id)
    succeeded, retried = [], 0
    with tempfile.TemporaryDirectory(prefix="wtl-demo-piece-") as tmp:
        root = Path(tmp) / "piece"
        writer = episode_writer(root, repo_id, suite, suite.features(images=True), images=True)
        for batch, again in _record(env_id, piece, width, True, progress):
            done = slice(len(succeeded), len(succeeded) + len(batch))
            _write(writer, suite, jobs[done], piece.env_tasks[done], batch)
            succeeded += [episode.success for episode in batch]
            retried += again
        writer.finalize()
        files = {str(f.relative_to(root)): f.read_bytes() for f in root.rglob("*") if f.is_file()}
    return files, succeeded, retried


def _unpack(files: dict[str, bytes], root: Path) -> Path:
    for name, data in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_bytes(data)
    return root


def _record(
    env_id: str,
    planned: _Episodes,
    width: int,
    images: bool,
    progress: Callable[..., None],
) -> Iterator[tuple[list[Episode], int]]:
    """The expert's episodes of ``planned``, batch by batch of ``width``, a failed one
    re-recorded up to ``MAX_RETRIES`` times; with each batch, how many of it failed at first.
    An episode with noise executes it (``ExecutedNoise``) and records the expert's commands."""
    env_tasks, keys, noise_std = planned.env_tasks, planned.keys, planned.noise_std
    suite = get_suite(env_id)
    env_kwargs = image_observations(images)
    envs = make_vector_env(env_id, min(width, len(env_tasks)), **env_kwargs)
    # re-recordings are few: a narrow vector env, so they do not pay for a full batch
    retry_envs = make_vector_env(env_id, min(RETRY_ENVS, width), **env_kwargs)

    def demonstrate(index: list[int], attempt: int) -> list[Episode]:
        attempt_keys = [(*keys[i], attempt) for i in index]
        styles = [stream_seed("demo_style", *k) for k in attempt_keys]
        stds = [noise_std[i] for i in index]
        noise_seeds = [stream_seed("demo_noise", *k) for k in attempt_keys]
        commands: list[list[np.ndarray]] = []  # per batch, the expert's commands step by step

        def make_act(batch: np.ndarray):
            expert = suite.expert_policy(
                [env_tasks[index[i]] for i in batch], [styles[i] for i in batch]
            )
            if not any(stds):
                return expert
            return _noisy(
                expert,
                [stds[i] for i in batch],
                [noise_seeds[i] for i in batch],
                planned.noise_dims,
                commands,
            )

        run_envs = retry_envs if attempt else envs
        episodes = rollout_in_batches(
            run_envs,
            make_act,
            [env_tasks[i] for i in index],
            [stream_seed("demo", *k) for k in attempt_keys],
            suite.max_steps,
            info_keys=suite.info_keys,
        )
        if commands:  # record what the expert commanded, not what was executed
            _keep_commands(episodes, commands, run_envs.num_envs)
        return episodes

    try:
        for start in range(0, len(env_tasks), envs.num_envs):
            index = list(range(start, min(start + envs.num_envs, len(env_tasks))))
            episodes = demonstrate(index, 0)
            failed_first = 0
            for attempt in range(1, MAX_RETRIES + 1):
                failed = [j for j, episode in enumerate(episodes) if not episode.success]
                if not failed:
                    break
                if attempt == 1:
                    failed_first = len(failed)
                for j, episode in zip(
                    failed, demonstrate([index[j] for j in failed], attempt), strict=True
                ):
                    episodes[j] = episode
            progress(len(index))
            yield episodes, failed_first
    finally:
        envs.close()
        retry_envs.close()


def _keep_commands(episodes: list[Episode], commands: list, width: int) -> None:
    """Each episode's actions replaced by the expert's commands: entry b of ``commands`` is
    ``rollout_in_batches``' b-th batch of ``width``, step by step (T, width, A)."""
    for b, steps in enumerate(commands):
        batch = np.stack(steps)
        for row, episode in enumerate(episodes[b * width : (b + 1) * width]):
            episode.actions = batch[: episode.length, row].astype(episode.actions.dtype)


def _noisy(expert, stds: list[float], seeds: list[int], dims: tuple[int, ...], commands: list):
    """``expert`` executing Gaussian noise of ``stds[row]`` on ``dims``, each row from its own
    seed; every step's clean commands are appended to a new entry of ``commands``."""
    rngs = [np.random.default_rng(s) for s in seeds]
    scale = np.asarray(stds)[:, None]
    steps: list[np.ndarray] = []
    commands.append(steps)

    def act(obs, step: int) -> np.ndarray:
        clean = np.asarray(expert(obs, step))
        steps.append(clean.copy())
        executed = clean.astype(np.float64)
        draws = np.stack([rng.standard_normal(len(dims)) for rng in rngs])
        executed[:, list(dims)] += scale * draws
        return executed.astype(clean.dtype)

    return act
