"""The generic stage runner: versions, staleness, atomic materialisation.

It knows stages only as registered functions with params, inputs and one output; nothing here
is about robots. A stage's version is a fingerprint of its function, params, the versions of
its inputs and its code version, so the same inputs always give the same version.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import shutil
import statistics
import sys
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from pipeline.code_version import code_version
from pipeline.config import ConfigError, PipelineConfig
from pipeline.lineage import (
    abandoned_temp_dirs,
    aside_dir,
    complete_versions,
    is_complete,
    lock_path,
    read_lineage,
    temp_dir,
    temp_dirs_of,
    version_dir,
    write_lineage,
)
from pipeline.locks import locked
from pipeline.registry import get_stage
from pipeline.workers import WorkerPool, in_worker, limit_torch_threads, usable_cpus
from pipeline.workers import slot as worker_slot


def _torch_threads() -> dict[str, int]:
    """torch's intra-op threads, where the stage used torch: CPU sums are ordered by it, so
    two trainings are bit-identical only at the same count."""
    torch = sys.modules.get("torch")
    return {"torch_threads": torch.get_num_threads()} if torch is not None else {}


class StageCodeChanged(RuntimeError):
    """A stage's source changed between a run's start and the stage's turn."""


@dataclass
class StageContext:
    """What a stage function gets besides its params: where to read and where to write."""

    stage: str
    version: str
    output: Path  # a temporary dir; moved into place only after the function returns
    inputs: dict[str, Path]  # input role -> finished upstream output
    lineage: dict[str, Any]
    quiet: bool = False
    # the run's -j: whether, and how widely, the stage may split its independent work (its
    # training seeds, its trial policy's seeds) into processes (workers.map_jobs)
    processes: int = 1
    # what the run measured of itself (wall-clock rates, times): kept in wtl_run.json beside
    # the lineage, not in the output, so two runs of one version make identical content
    timings: dict[str, Any] = field(default_factory=dict)
    _bars: list = field(default_factory=list)

    def progress(self, total: int, desc: str | None = None, unit: str = "it") -> tqdm:
        label = f"{self.stage}" + (f" {desc}" if desc else "")
        if not self.quiet and _in_ray_task():  # Ray's driver draws the bars of its tasks
            from pipeline.ray_executor import ProgressBar

            bar = ProgressBar(total, label, unit)
            self._bars.append(bar)
            return bar
        bar = tqdm(
            total=total,
            desc=label,
            unit=unit,
            disable=self.quiet,
            position=worker_slot(),  # side-by-side stages keep a terminal line each
            leave=True,
            dynamic_ncols=True,
            file=sys.stderr,
        )
        self._bars.append(bar)
        return bar


@dataclass(frozen=True)
class StageStatus:
    stage: str
    version: str
    state: str  # "up to date" | "stale" | "missing"
    reasons: tuple[str, ...] = ()
    path: Path | None = None
    duration_s: float | None = None  # how long the up-to-date output took to make

    def line(self) -> str:
        why = f" ({'; '.join(self.reasons)})" if self.reasons else ""
        took = f"  made in {self.duration_s:.1f}s" if self.duration_s is not None else ""
        return f"{self.stage:<24} {self.version}  {self.state}{why}{took}"


def _in_ray_task() -> bool:
    """Whether this process runs a Ray executor's task (ray is imported only then)."""
    if "pipeline.ray_executor" not in sys.modules:
        return False
    return sys.modules["pipeline.ray_executor"].in_ray_task()


def _print(line: str) -> None:
    print(line, flush=True)


def fingerprint(data: Any) -> str:
    blob = json.dumps(data, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:12]


def stage_versions(config: PipelineConfig) -> dict[str, dict[str, Any]]:
    """For every stage: its version and what went into it, in dependency order."""
    out: dict[str, dict[str, Any]] = {}
    for name, spec in config.stages.items():
        inputs = {role: out[upstream]["version"] for role, upstream in spec.deps.items()}
        facts = {
            "fn": spec.fn,
            "params": spec.params,
            "inputs": inputs,
            "code_version": code_version(spec.module),
        }
        out[name] = {**facts, "version": fingerprint(facts)}
    return out


def status(config: PipelineConfig, out: Path) -> list[StageStatus]:
    versions = stage_versions(config)
    result = []
    for name, spec in config.stages.items():
        facts = versions[name]
        path = version_dir(out, name, facts["version"])
        if is_complete(path):
            took = read_lineage(path).get("duration_s")
            result.append(
                StageStatus(name, facts["version"], "up to date", path=path, duration_s=took)
            )
            continue
        existing = complete_versions(out, name)
        if not existing:
            result.append(StageStatus(name, facts["version"], "missing"))
            continue
        _, previous = existing[0]
        result.append(
            StageStatus(name, facts["version"], "stale", _why_stale(spec.deps, facts, previous))
        )
    return result


def _why_stale(deps: dict[str, str], facts: dict, previous: dict) -> tuple[str, ...]:
    reasons = []
    old_params = previous.get("params", {})
    changed = sorted(
        k
        for k in set(facts["params"]) | set(old_params)
        if facts["params"].get(k) != old_params.get(k)
    )
    if changed:
        reasons.append("params changed: " + ", ".join(changed))
    if previous.get("code_version") != facts["code_version"]:
        reasons.append("code changed")
    old_inputs = {role: i.get("version") for role, i in previous.get("inputs", {}).items()}
    for role, version in facts["inputs"].items():
        if old_inputs.get(role) != version:
            reasons.append(f"upstream {deps[role]} changed")
    if previous.get("fn") != facts["fn"]:
        reasons.append("stage function changed")
    return tuple(reasons) or ("version changed",)


EXECUTORS = ("local", "ray")


def run(
    config: PipelineConfig,
    out: Path,
    targets: list[str] | None = None,
    force: bool = False,
    quiet: bool = False,
    log=_print,
    jobs: int | None = 1,
    threads: int = 1,
    executor: str = "local",
    ray_address: str | None = None,
) -> dict[str, Path]:
    """Run ``targets`` (default: the config's ``default_targets``, else all) and whatever
    they need that is out of date.

    ``jobs`` stages run side by side (in worker processes, each as soon as its inputs are
    made), each with ``threads`` torch threads; None: this machine's usable CPUs, or the
    Ray cluster's CPUs / ``threads``. ``executor`` "ray" makes every stage a Ray task on the
    cluster at ``ray_address`` (a local one when None; ``pipeline.ray_executor``). None of
    them is part of a version; ``threads`` is recorded with each run (CPU sums depend on
    it), ``jobs`` and the executor change nothing made.
    Returns the output path of every stage in the closure.
    """
    if executor not in EXECUTORS:
        raise ValueError(f"executor {executor!r}: expected one of {', '.join(EXECUTORS)}")
    out = Path(out)
    targets = targets or list(config.default_targets) or None
    unknown = [t for t in targets or [] if t not in config.stages]
    if unknown:
        raise ConfigError(
            f"{config.path}: no stage named {', '.join(map(repr, unknown))}; "
            f"declared: {', '.join(config.stages)}"
        )
    names = config.upstream_closure(targets) if targets else list(config.stages)
    forced = set(config.upstream_closure(targets) if targets else config.stages) if force else set()
    for leftover in abandoned_temp_dirs(out):
        shutil.rmtree(leftover, ignore_errors=True)

    versions = stage_versions(config)
    paths = {name: version_dir(out, name, versions[name]["version"]) for name in names}
    todo = [name for name in names if name in forced or not is_complete(paths[name])]

    def make(name: str, jobs: int) -> tuple:
        return (config, name, versions[name], paths, out, quiet, name in forced, jobs)

    if executor == "local":
        jobs = jobs or usable_cpus()
        if jobs > 1 and len(todo) > 1:
            _log_skipped(names, todo, versions, log)
            pool = WorkerPool(min(jobs, len(todo)), threads, preload=(__name__,))
            _make_concurrently(config, [make(n, jobs) for n in todo], pool, out)
            return paths
        if todo:
            limit_torch_threads(threads)
        for name in names:  # in dependency order, in this process
            if name in todo:
                _make(*make(name, jobs), log=log)
            else:
                _log_skipped([name], todo, versions, log)
        return paths
    _log_skipped(names, todo, versions, log)
    if todo:
        from pipeline.ray_executor import RayPool, ray_session

        with ray_session(ray_address, jobs * threads if jobs else None) as cpus:
            if threads > cpus:
                raise ConfigError(f"--threads {threads}: the Ray cluster has {cpus} CPUs")
            jobs = jobs or max(1, cpus // threads)
            pool = RayPool(jobs, threads, (__name__,))
            _make_concurrently(config, [make(n, jobs) for n in todo], pool, out)
    return paths


def _log_skipped(names: list[str], todo: list[str], versions: dict, log) -> None:
    for name in names:
        if name not in todo:
            log(f"[skip] {name} {versions[name]['version']} up to date")


def _make(
    config, name, facts, paths, out: Path, quiet: bool, forced: bool, processes: int, log=_print
) -> None:
    """Make one stage's version unless another run has (or is making) it."""
    # the module that registers the stage: a worker process has imported only the runner
    module = config.stages[name].module
    importlib.import_module(module)
    # a worker imports stage code when its job comes: from an edit made since the run
    # began, which the version (computed at the start) would not say
    if in_worker() and (now := code_version(module)) != facts["code_version"]:
        raise StageCodeChanged(
            f"{name}: its code changed on disk after this run computed its version "
            f"({facts['code_version']} -> {now}); run again"
        )
    final = paths[name]
    # one run makes a version at a time; a second waits, then uses what the first made
    lock = lock_path(out, name, facts["version"])
    with locked(lock, on_wait=lambda: log(f"[wait] {name}: another run is making it")):
        if is_complete(final) and not forced:
            log(f"[skip] {name} {facts['version']} made by another run")
            return
        log(f"[run]  {name} {facts['version']}")
        _materialise(config, name, facts, final, paths, out, quiet, processes, log)


def _make_concurrently(config, make: list[tuple], pool, out: Path) -> None:
    """Every stage of ``make`` in ``pool`` (local workers or Ray tasks), as many at a time
    as it has room for, each as soon as its upstream stages are made. The first failure
    stops new starts; the stages running then finish, and the failure is raised."""
    waiting = {args[1]: args for args in make}
    priority = _priorities(config, list(waiting), out)
    running: set[str] = set()
    failure: BaseException | None = None
    with pool:
        while waiting or running:
            ready = sorted(
                (
                    name
                    for name in waiting
                    if not set(config.stages[name].deps.values()) & (set(waiting) | running)
                ),
                key=lambda name: priority[name],
                reverse=True,
            )
            while failure is None and ready and pool.idle:
                name = ready.pop(0)
                pool.submit(name, _make, *waiting.pop(name))
                running.add(name)
            if not running:
                break
            for name, ok, value in pool.wait():
                running.discard(name)
                if not ok and failure is None:
                    failure = value
    if failure is not None:
        raise failure


def _priorities(config, names: list[str], out: Path) -> dict[str, tuple[float, int]]:
    """Which waiting stage to start first: the one heading the longest path of waiting
    stages, each weighted by how long its last run in ``out`` took (any version), else by
    its ``expected_s`` in stages.yaml, else by the median of those measured (1 where none
    is); then the deeper one (the further along its chain). After the gripper's demos that
    starts pi_I, whose trials and pi_II wait on it, then MAML MIL, the longest training,
    and BC, whose only dependent is the evaluation, last."""
    measured = {}
    for name in names:
        made = complete_versions(out, name)
        if made and made[0][1].get("duration_s") is not None:
            measured[name] = float(made[0][1]["duration_s"])
    typical = statistics.median(measured.values()) if measured else 1.0
    declared = {name: config.stages[name].expected_s for name in names}
    weight = {
        name: measured.get(name, typical if declared[name] is None else declared[name])
        for name in names
    }
    deps = {name: set(config.stages[name].deps.values()) for name in names}
    path: dict[str, float] = {}
    for name in reversed(names):  # dependency order reversed: dependents first
        below = [path[d] for d in names if name in deps[d]]
        path[name] = weight[name] + max(below, default=0.0)
    depth: dict[str, int] = {}
    for name in names:
        depth[name] = 1 + max((depth[u] for u in deps[name] if u in depth), default=0)
    return {name: (path[name], depth[name]) for name in names}


def _materialise(
    config, name, facts, final: Path, paths, out: Path, quiet: bool, processes: int, log
) -> None:
    spec = config.stages[name]
    registered = get_stage(spec.fn)
    tmp = temp_dir(out, name, facts["version"])
    for leftover in temp_dirs_of(out, name, facts["version"]):  # we hold the version's lock
        shutil.rmtree(leftover, ignore_errors=True)
    tmp.mkdir(parents=True)
    inputs = {role: paths[upstream] for role, upstream in spec.deps.items()}
    lineage = {
        "stage": name,
        "fn": spec.fn,
        "version": facts["version"],
        "params": spec.params,
        "inputs": {
            role: {"stage": upstream, "version": facts["inputs"][role]}
            for role, upstream in spec.deps.items()
        },
        "code_version": facts["code_version"],
        "seed": spec.params.get("seed"),
        "preset": config.preset,
        "output": spec.output,
    }
    ctx = StageContext(name, facts["version"], tmp, inputs, lineage, quiet, processes)
    started = time.perf_counter()
    run_facts = {}
    try:
        registered.fn(registered.params_type(**spec.params), ctx)
        run_facts = {
            "created_at": datetime.now(UTC).isoformat(),
            "duration_s": round(time.perf_counter() - started, 3),
            **({"timings": ctx.timings} if ctx.timings else {}),
            **_torch_threads(),
        }
        write_lineage(tmp, spec.output, lineage, run_facts)
        if final.exists():  # a forced re-run: the old output steps aside, then goes
            aside = aside_dir(out, name, facts["version"])
            final.rename(aside)
            tmp.rename(final)
            shutil.rmtree(aside)
        else:
            tmp.rename(final)  # atomic on one filesystem: the output appears whole or not at all
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        for bar in ctx._bars:
            bar.close()
    log(f"[done] {name} {facts['version']} in {run_facts['duration_s']:.1f}s -> {final}")


def output_path(config: PipelineConfig, out: Path, stage: str) -> Path:
    """The finished output of ``stage`` at the config's current version; error if absent."""
    version = stage_versions(config)[stage]["version"]
    path = version_dir(Path(out), stage, version)
    if not is_complete(path):
        raise FileNotFoundError(
            f"stage {stage!r} version {version} is not materialised under {out}; "
            f"run `wtl run {stage} --preset {config.preset}`"
        )
    return path


def garbage(configs: list[PipelineConfig], out: Path) -> list[Path]:
    """Outputs no preset of ``configs`` points at, plus abandoned temp dirs."""
    keep = set()
    for config in configs:
        for name, facts in stage_versions(config).items():
            keep.add(version_dir(out, name, facts["version"]))
    found = list(abandoned_temp_dirs(out))
    if out.is_dir():
        for stage_root in sorted(p for p in out.iterdir() if p.is_dir()):
            if stage_root.name.startswith("."):  # a pull's staging dir, not a stage's
                continue
            for child in sorted(stage_root.iterdir()):
                if is_complete(child) and child not in keep:
                    found.append(child)
    return found


__all__ = [
    "StageContext",
    "StageStatus",
    "garbage",
    "output_path",
    "read_lineage",
    "run",
    "stage_versions",
    "status",
]
