"""Tiny stages for runner tests: they write text files, no robots involved."""

import os
import signal
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

from pipeline.registry import stage


@dataclass
class SourceParams:
    n: int = 3
    scale: float = 1.0
    label: str = "x"
    seed: int = 0
    fail: bool = False
    sleep_s: float = 0.0
    killed: bool = False  # the process dies as if the OOM killer took it
    pool: bool = False  # computes its values in a process of its own (as BC + SAC's agents)


def _meet_the_others() -> None:
    """With WTL_TOY_MEET=DIR:COUNT set, wait until COUNT toy sources have started: proof that
    they run at the same time, whatever the workers' start-up took (it sits outside the
    params, so the stage versions and outputs are those of a run without it)."""
    if not (meet := os.environ.get("WTL_TOY_MEET")):
        return
    folder, count = meet.rsplit(":", 1)
    Path(folder, f"started-{os.getpid()}").touch()
    deadline = time.monotonic() + 60
    while len(list(Path(folder).iterdir())) < int(count):
        if time.monotonic() > deadline:
            raise TimeoutError(f"toy_source: the other sources never started ({meet})")
        time.sleep(0.05)


def _values(n: int, scale: float) -> str:
    return "\n".join(str(i * scale) for i in range(n))


@stage("toy_source", params=SourceParams, output="checkpoint")
def toy_source(params: SourceParams, ctx) -> None:
    _meet_the_others()
    if params.pool:
        with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
            values = pool.submit(_values, params.n, params.scale).result()
    else:
        values = _values(params.n, params.scale)
    (ctx.output / "values.txt").write_text(values)
    (ctx.output / "partial.txt").write_text("half written")
    time.sleep(params.sleep_s)
    if params.fail:
        raise RuntimeError("toy_source was told to fail")
    if params.killed:
        os.kill(os.getpid(), signal.SIGKILL)


@dataclass
class DoubleParams:
    factor: int = 2


@stage("toy_double", params=DoubleParams, output="checkpoint", inputs=("source",))
def toy_double(params: DoubleParams, ctx) -> None:
    values = Path(ctx.inputs["source"], "values.txt").read_text().split()
    (ctx.output / "values.txt").write_text("\n".join(str(float(v) * params.factor) for v in values))


@stage(
    "toy_sum",
    params=DoubleParams,
    output="checkpoint",
    inputs=("source",),
    optional_inputs=("extra",),
)
def toy_sum(params: DoubleParams, ctx) -> None:
    total = sum(float(v) for v in Path(ctx.inputs["source"], "values.txt").read_text().split())
    if "extra" in ctx.inputs:
        total += sum(float(v) for v in Path(ctx.inputs["extra"], "values.txt").read_text().split())
    (ctx.output / "values.txt").write_text(str(total))


# a pipeline of toy stages for fault injection (tests/test_reliability.py,
# benchmarks/fault_injection.py): a many-file output, a slow stage and what reads it
FAULT_PIPELINE = """
stages:
  files:
    fn: toy_files
    params: {n_files: 400}
  slow:
    fn: toy_source
    params: {n: 3, sleep_s: 1.5}
  after:
    fn: toy_double
    deps: {source: slow}
"""


@dataclass
class FilesParams:
    n_files: int = 200
    sleep_s: float = 0.0


@stage("toy_files", params=FilesParams, output="checkpoint")
def toy_files(params: FilesParams, ctx) -> None:
    """Many files, each carrying this run's marker: an output mixing two runs' files is
    caught by comparing it with its lineage's manifest."""
    marker = f"{time.time_ns()}"
    for i in range(params.n_files):
        (ctx.output / f"f{i:04d}.txt").write_text(marker)
    time.sleep(params.sleep_s)


def doubled(value: int, progress) -> int:
    """A map_jobs job: reports one unit of progress, fails on a negative value."""
    if value < 0:
        raise ValueError(f"doubled: {value} is negative")
    progress(1, last=value)
    return 2 * value


def meets(folder: str, count: int, progress) -> bool:
    """A map_jobs job that ends only once ``count`` such jobs have started: they run at once."""
    os.environ["WTL_TOY_MEET"] = f"{folder}:{count}"
    _meet_the_others()
    return True
