"""The Ray executor (``wtl run --executor ray``): stages, and a stage's pieces, as Ray tasks.

The runner hands its stages to a ``RayPool`` instead of its local ``WorkerPool`` (the same
``submit`` / ``wait`` / ``idle`` / ``busy``), and a stage run by Ray hands its independent
pieces (training seeds, a trial policy's seeds: ``workers.map_jobs``) to another, so Ray
places everything on the cluster by its CPUs (and GPUs, for the pieces). The functions that
run are the local executor's, at the same torch thread count, so a stage has the same version
and writes the same bytes under either executor: the executor is not part of a version.

A task whose worker dies (killed, out of memory, a node lost) is retried by Ray
(``max_retries``); a stage is atomic under retries as under the local executor (it writes a
temp dir, the runner renames it into place once the function returns, and a retry starts
from a clean temp dir). A job's exception is not retried: it is raised in the driver.

Every node runs the same checkout with the same virtual environment (``uv sync``), started
from it (``uv run ray start ...``), and sees ``--out`` at the same path (a shared
filesystem): stages read their inputs, and write their outputs, by path.
"""

from __future__ import annotations

import importlib
import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

# Ray >= 2.44 rebuilds the driver's `uv run` environment for every worker unless told not to;
# ours run in the venv they were started from (the same interpreter, the same packages)
os.environ.setdefault("RAY_ENABLE_UV_RUN_RUNTIME_ENV", "0")
# Ray starts its workers at niceness 15 by default, so beside any normal-priority job a stage
# under Ray got a sliver of the CPU (one Ray test: 602 s beside a busy run, 31 s alone). At 0,
# a worker keeps the niceness of the process that started the cluster, as the local
# executor's do; a cluster of `ray start` has the niceness its own environment gives it
os.environ.setdefault("RAY_worker_niceness", "0")

import ray  # noqa: E402
from ray.exceptions import RayError, RayTaskError  # noqa: E402
from ray.experimental import tqdm_ray  # noqa: E402

from pipeline import workers  # noqa: E402

RETRIES = 3  # a task whose worker dies is run again up to this many times
_WAIT_S = 0.5  # how often a waiting pool passes on its jobs' progress
_REPORT_EVERY_S = 0.5  # a job sends its progress at most this often


@contextmanager
def ray_session(address: str | None = None, cpus: int | None = None) -> Iterator[int]:
    """Connected to the Ray cluster at ``address``, or to a local one started here with
    ``cpus`` CPUs (and shut down after) when there is none; yields the cluster's CPUs."""
    if ray.is_initialized():  # a driver of its own already connected (a notebook, a test)
        yield int(ray.cluster_resources().get("CPU", 1))
        return
    common = {"include_dashboard": False, "logging_level": "WARNING"}
    if address:
        ray.init(address=address, **common)
    else:
        ray.init(num_cpus=cpus or workers.usable_cpus(), **common)
    try:
        yield int(ray.cluster_resources().get("CPU", 1))
    finally:
        ray.shutdown()


def cluster_gpus() -> int:
    return int(ray.cluster_resources().get("GPU", 0))


def in_ray_task() -> bool:
    return ray.is_initialized() and ray.get_runtime_context().get_task_id() is not None


class ProgressBar(tqdm_ray.tqdm):
    """A stage's progress bar in a Ray task: drawn by the driver (Ray's tqdm), with tqdm's
    ``set_postfix`` the stages use."""

    def __init__(self, total: int, desc: str, unit: str) -> None:
        super().__init__(total=total, desc=desc, unit=unit)
        self._base_desc = desc

    def set_postfix(self, **postfix: Any) -> None:
        text = ", ".join(f"{k}={v}" for k, v in postfix.items())
        self.set_description(f"{self._base_desc} [{text}]")


@ray.remote(num_cpus=0)
class _ProgressRelay:
    """Where a pool's jobs send their progress, for the pool to pass on as it waits."""

    def __init__(self) -> None:
        self._reports: list[tuple[Any, int, dict]] = []

    def add(self, key: Any, n: int, postfix: dict) -> None:
        self._reports.append((key, n, postfix))

    def drain(self) -> list[tuple[Any, int, dict]]:
        reports, self._reports = self._reports, []
        return reports


class _Reporter:
    """A job's ``report_progress``: units summed and sent to the relay at most every
    ``_REPORT_EVERY_S`` (a training step reports once per step), the rest when it ends."""

    def __init__(self, relay, key: Any) -> None:
        self._relay, self._key = relay, key
        self._n, self._postfix, self._sent = 0, {}, time.monotonic()

    def __call__(self, n: int, postfix: dict) -> None:
        self._n += n
        self._postfix = postfix or self._postfix
        if time.monotonic() - self._sent >= _REPORT_EVERY_S:
            self.flush()

    def flush(self) -> None:
        if self._n:
            self._relay.add.remote(self._key, self._n, self._postfix)
        self._n, self._sent = 0, time.monotonic()


def _run_job(key: Any, fn: Callable, args: tuple, threads: int, preload: tuple, relay) -> Any:
    """A pool's job in a Ray worker, set up as a local worker sets up its jobs."""
    reporter = _Reporter(relay, key) if relay is not None else None
    workers.enter_pool(0, reporter)
    workers.limit_torch_threads(threads)
    for module in preload:
        importlib.import_module(module)
    try:
        return fn(*args)
    finally:
        if reporter is not None:
            reporter.flush()
        workers.enter_pool(None, None)  # a Ray worker runs other tasks after this one


_remote_job = ray.remote(_run_job)


class RayPool:
    """Up to ``size`` jobs at a time as Ray tasks of ``threads`` CPUs (and ``gpus`` GPUs)
    each; the interface of ``workers.WorkerPool``."""

    def __init__(
        self,
        size: int,
        threads: int = 1,
        preload: tuple[str, ...] = (),
        on_progress: Callable[..., None] | None = None,
        gpus: int = 0,
        retries: int = RETRIES,
    ) -> None:
        self._size, self._threads, self._preload = size, threads, preload
        self._on_progress = on_progress
        self._relay = _ProgressRelay.remote() if on_progress is not None else None
        self._options = {
            "num_cpus": threads,
            "num_gpus": gpus,
            "max_retries": retries,
            "retry_exceptions": False,  # a job's own exception is an answer, not bad luck
        }
        self._retries = retries
        self._running: dict[ray.ObjectRef, Any] = {}

    @property
    def idle(self) -> int:
        return self._size - len(self._running)

    @property
    def busy(self) -> int:
        return len(self._running)

    def submit(self, key: Any, fn: Callable, *args: Any) -> None:
        # the task's name prefixes its log lines in the driver: "(reacher_bc pid=...)"
        name = key if isinstance(key, str) else f"{fn.__name__}[{key}]"
        task = _remote_job.options(name=name, **self._options)
        ref = task.remote(key, fn, args, self._threads, self._preload, self._relay)
        self._running[ref] = key

    def wait(self) -> list[tuple[Any, bool, Any]]:
        """Block until at least one job ends: (key, ok, result or exception) for each."""
        if not self._running:
            return []
        ready: list = []
        while not ready:
            ready, _ = ray.wait(list(self._running), num_returns=1, timeout=_WAIT_S)
            self._pass_on_progress()
        done = []
        for ref in ready:
            key = self._running.pop(ref)
            try:
                done.append((key, True, ray.get(ref)))
            except RayTaskError as err:  # the job raised: its own exception, as locally
                cause = err.cause if isinstance(err.cause, BaseException) else err
                done.append((key, False, cause))
            except RayError as err:  # its worker died on every try
                died = f"the Ray worker running {key} died ({self._retries + 1} tries): {err}"
                done.append((key, False, workers.WorkerDied(died)))
        self._pass_on_progress()
        return done

    def _pass_on_progress(self) -> None:
        if self._relay is None or self._on_progress is None:
            return
        for key, n, postfix in ray.get(self._relay.drain.remote()):
            self._on_progress(key, n, **postfix)

    def close(self) -> None:
        """Cancel what still runs (a KeyboardInterrupt in the task: its ``finally`` clauses
        run, so its temp dir goes) and wait for it to stop."""
        for ref in self._running:
            ray.cancel(ref)
        if self._running:
            ray.wait(list(self._running), num_returns=len(self._running), timeout=30)
        self._running.clear()
        if self._relay is not None:
            ray.kill(self._relay)

    def __enter__(self) -> RayPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
