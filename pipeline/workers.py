"""A small pool of worker processes that run one job at a time each.

The runner uses it to run independent stages side by side. Workers are spawned, not forked:
a forked child of a process that has touched CUDA or torch's thread pools can hang, and a
spawned worker pays its imports (torch, lerobot: ~10 s) once, then runs any number of jobs.
Each worker limits torch to ``threads`` intra-op threads before its first job: on a shared
machine, two processes of one thread each run ~10x faster than one of two threads (and
ours run side by side, so one thread each is the default).

Workers import from the source tree when they need a module, so a job that imports code
edited since the parent started would run that edit: ``preload`` imports the caller's own
modules as the pool starts, and the runner checks a stage's code version in the worker.

A job is a picklable top-level function and its arguments; its exception comes back to the
parent and is raised there; ``report_progress(n)`` in a job reaches the pool's
``on_progress``. ``map_jobs`` is the stage-side use: independent pieces of one stage (its
training seeds, its trial policy's seeds) in processes of their own, results in order. A
worker that dies (killed, out of memory) is an error naming its job. Closing the pool (or
leaving its ``with`` block by an exception) stops the workers with SIGTERM, which they turn
into ``SystemExit`` so that a stage's ``finally`` clauses run; a worker whose parent dies
without closing it (killed outright) stops the same way within a second.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def limit_torch_threads(threads: int) -> None:
    """torch's intra-op threads in this process (CPU sums are ordered by it, so two runs are
    bit-identical only at the same count: it is recorded with every run). Without importing
    torch: where it is not imported yet, OpenMP's variable sets the count it starts with."""
    os.environ["OMP_NUM_THREADS"] = str(threads)
    torch = sys.modules.get("torch")
    if torch is not None and torch.get_num_threads() != threads:
        torch.set_num_threads(threads)


class WorkerDied(RuntimeError):
    """A worker exited while it ran a job."""


@dataclass
class _Worker:
    process: multiprocessing.process.BaseProcess
    conn: Connection
    job: Any = None  # the key of the job it runs, None when idle


_terminating = False  # a TERM reached this process: a worker stops once its job has unwound


def _terminated(signum, _frame) -> None:
    global _terminating
    _terminating = True
    raise SystemExit(128 + signum)


def unwind_on_sigterm() -> None:
    """A TERM (a timeout, a kill, the pool closing) unwinds like Ctrl-C: every ``finally``
    runs, so temp dirs, temporary clones and servers go with the process."""
    signal.signal(signal.SIGTERM, _terminated)


_slot: int | None = None  # this process's place in its pool (None outside a pool)
# how a job's progress reaches its pool: the pipe of a local worker, a Ray executor's relay
_reporter: Callable[[int, dict], None] | None = None


@dataclass(frozen=True)
class _Progress:
    n: int
    postfix: dict


def report_progress(n: int = 1, **postfix: Any) -> None:
    """In a worker's job: ``n`` more units done, and what to show beside the count (the
    pool's ``on_progress`` hears both)."""
    if _reporter is not None:
        _reporter(n, postfix)


def enter_pool(index: int | None, reporter: Callable[[int, dict], None] | None) -> None:
    """This process now runs a pool's jobs (``index`` None: no longer): ``in_worker()``
    holds, progress goes to ``reporter`` (the local pool's pipe, a Ray executor's relay)."""
    global _slot, _reporter
    _slot, _reporter = index, reporter


def slot() -> int:
    """Which worker of its pool this process is (0 outside a pool): where its progress bar
    goes on a terminal that shows several."""
    return _slot or 0


def in_worker() -> bool:
    return _slot is not None


def _stop_with_parent(poll_s: float = 1.0) -> None:
    """Stop this worker (a TERM, so its job unwinds) once its parent is gone: a runner killed
    outright (SIGKILL, the OOM killer, a script's plain TERM) cannot close its pool, and an
    orphaned worker would run its stage to the end and publish it, minutes of CPU later."""
    parent = os.getppid()

    def watch() -> None:
        # blocked here, the kernel gives every TERM to the main thread: only there does it
        # interrupt a blocking call (a pipe's recv) so that its handler runs at once
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM, signal.SIGINT})
        while os.getppid() == parent:
            time.sleep(poll_s)
        signal.pthread_kill(threading.main_thread().ident, signal.SIGTERM)

    threading.Thread(target=watch, name="stop-with-parent", daemon=True).start()


def _serve(conn: Connection, threads: int, index: int, preload: tuple[str, ...]) -> None:
    enter_pool(index, lambda n, postfix: conn.send(_Progress(n, postfix)))
    unwind_on_sigterm()
    _stop_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C: the parent stops us with TERM
    limit_torch_threads(threads)
    for module in preload:  # now, as the parent starts, not when the first job comes
        importlib.import_module(module)
    while True:
        try:
            message = conn.recv()
        except EOFError:  # the parent is gone
            return
        if message is None:
            return
        key, fn, args = message
        try:
            outcome = (key, True, fn(*args))
        except BaseException as err:  # noqa: BLE001 (the parent re-raises it)
            outcome = (key, False, err)
        try:
            conn.send(outcome)
        except Exception as err:  # an exception that does not pickle: its text does
            conn.send((key, False, RuntimeError(f"{type(outcome[2]).__name__}: {err}")))
        if _terminating:
            # the TERM may have come from the pool closing while the job unwound from an
            # earlier one: waiting for the next job would hold that close for its 30 s
            return


class WorkerPool:
    """``size`` spawned workers; ``submit`` a job to an idle one, ``wait`` for results."""

    def __init__(
        self,
        size: int,
        threads: int = 1,
        preload: tuple[str, ...] = (),
        on_progress: Callable[..., None] | None = None,
    ) -> None:
        context = multiprocessing.get_context("spawn")
        # on_progress(job key, units, **postfix) hears report_progress in a job
        self._on_progress = on_progress
        self._workers: list[_Worker] = []
        for index in range(size):
            parent, child = context.Pipe()
            # not a daemon: a stage may start processes of its own (BC + SAC's agents); an
            # orphaned worker stops its job (_stop_with_parent) or ends at its pipe's EOF
            process = context.Process(target=_serve, args=(child, threads, index, preload))
            process.start()
            child.close()
            self._workers.append(_Worker(process, parent))

    @property
    def idle(self) -> int:
        return sum(w.job is None for w in self._workers)

    @property
    def busy(self) -> int:
        return len(self._workers) - self.idle

    def submit(self, key: Any, fn: Callable, *args: Any) -> None:
        worker = next(w for w in self._workers if w.job is None)
        worker.job = key
        worker.conn.send((key, fn, args))

    def wait(self) -> list[tuple[Any, bool, Any]]:
        """Block until at least one job ends: (key, ok, result or exception) for each."""
        busy = {w.conn: w for w in self._workers if w.job is not None}
        if not busy:
            return []
        done = []
        while not done:  # progress reports come in between
            for conn in wait(list(busy)):
                if (outcome := self._receive(busy[conn])) is not None:
                    done.append(outcome)
        return done

    def _receive(self, worker: _Worker) -> tuple[Any, bool, Any] | None:
        """The worker's next message: its job's outcome, or None for a progress report."""
        try:
            message = worker.conn.recv()
        except EOFError:
            worker.process.join(timeout=5)
            key, worker.job = worker.job, None
            self._workers.remove(worker)  # no job goes to a dead worker
            died = f"the worker running {key} died (exit code {worker.process.exitcode})"
            return key, False, WorkerDied(died)
        if isinstance(message, _Progress):
            if self._on_progress is not None:
                self._on_progress(worker.job, message.n, **message.postfix)
            return None
        worker.job = None
        return message

    def close(self) -> None:
        """Stop every worker: idle ones are told to exit, busy ones get SIGTERM."""
        for worker in self._workers:
            if worker.job is None and worker.process.is_alive():
                try:
                    worker.conn.send(None)
                except OSError:
                    pass
            elif worker.process.is_alive():
                worker.process.terminate()
        for worker in self._workers:
            worker.process.join(timeout=30)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join()
            worker.conn.close()

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _pool_for_pieces(
    jobs: int,
    local_size: int,
    threads: int,
    preload: tuple[str, ...],
    on_progress: Callable[..., None],
) -> WorkerPool:
    """Where a stage's pieces run: as Ray tasks when this process is one of a Ray executor's
    (``wtl run --executor ray``: Ray places them on the cluster, each piece with its own CPUs
    and, where the cluster has GPUs, a GPU), else in up to ``local_size`` local workers."""
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        from pipeline.ray_executor import RayPool, cluster_gpus

        return RayPool(jobs, threads, preload, on_progress, gpus=1 if cluster_gpus() else 0)
    return WorkerPool(min(local_size, jobs), threads, preload, on_progress)


def balanced_workers(jobs: int, processes: int) -> int:
    """How many workers run ``jobs`` equal jobs on ``processes`` cores: as few rounds as up to
    twice ``processes`` workers allow, and the jobs spread evenly over them, so that no round
    leaves a core idle. 3 seeds on 2 cores: 3 workers (in 2, the second round has one core
    idle; one-thread processes share a core without the slowdown of a multi-threaded one);
    5 seeds: 3 workers, rounds of 3 and 2 (4 workers: rounds of 4 and 1, the last seed alone
    for a whole round: 3 seed-times instead of 2.5)."""
    rounds = max(1, -(-jobs // (2 * processes)))
    return max(1, -(-jobs // rounds))


def map_jobs(
    fn: Callable[..., Any],
    jobs: list[tuple],
    processes: int,
    on_progress: Callable[..., None] = lambda n, **postfix: None,
) -> list[Any]:
    """``fn(*job, progress)`` for every job, the results in the jobs' order: one after another
    in this process when ``processes`` is 1 or there is one job, else side by side in
    ``balanced_workers`` workers at this process's torch thread count (so the same sums, the
    same results). Under the Ray executor every job is a Ray task and Ray places them by
    their CPUs. ``progress(n, **postfix)`` reaches ``on_progress`` from either. The first
    failure is raised once the jobs already running have ended."""
    if processes <= 1 or len(jobs) <= 1:
        return [fn(*job, on_progress) for job in jobs]
    torch = sys.modules.get("torch")
    threads = (
        torch.get_num_threads() if torch is not None else int(os.environ.get("OMP_NUM_THREADS", 1))
    )
    results: dict[int, Any] = {}
    failure: BaseException | None = None
    waiting = list(enumerate(jobs))
    with _pool_for_pieces(
        len(jobs),
        balanced_workers(len(jobs), processes),
        threads,
        preload=(fn.__module__,),  # as the pool starts: the code this process checked
        on_progress=lambda _key, n, **postfix: on_progress(n, **postfix),
    ) as pool:
        while waiting or pool.busy:
            while failure is None and waiting and pool.idle:
                index, job = waiting.pop(0)
                pool.submit(index, fn, *job, report_progress)
            if not pool.busy:
                break
            for index, ok, value in pool.wait():
                if ok:
                    results[index] = value
                elif failure is None:
                    failure = value
    if failure is not None:
        raise failure
    return [results[i] for i in range(len(jobs))]
