"""Data-parallel training of one seed with accelerate (LeRobot's own choice for lerobot-train).

``launch`` runs a training function in N processes under ``accelerate launch`` (DDP over gloo
on the CPU, NCCL on GPUs). Every process draws the same global batch from the same seeded
generators as a single process would, trains on its 1/N of the batch's tasks, and DDP
averages the gradients: the mean of N equal shards' mean losses is the global batch's mean
loss, so the run follows the single-process run up to the order of float sums. The global
batch (``batch_tasks``), the learning rate and the seeds are the stage's params whatever N
is (no lr scaling: the global batch does not grow). Process 0 writes the checkpoints, in the
single-process format.

Run as ``python -m pipeline.data_parallel JOB`` by ``accelerate launch`` only.
"""

from __future__ import annotations

import json
import os
import pickle
import socket
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch


@dataclass
class DataParallel:
    """How a training loop splits its steps: one process (the default: every method is the
    identity), or one of an accelerate launch's processes."""

    accelerator: Any = None

    @property
    def device(self) -> str | None:
        return None if self.accelerator is None else str(self.accelerator.device)

    @property
    def is_main(self) -> bool:
        return self.accelerator is None or self.accelerator.is_main_process

    def wrap(self, policy: torch.nn.Module) -> torch.nn.Module:
        """The module to call for the loss (DDP-wrapped: its backward averages gradients)."""
        return policy if self.accelerator is None else self.accelerator.prepare(policy)

    def shard(self, batch: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """This process's contiguous share of the batch's tasks (rows)."""
        if self.accelerator is None:
            return batch
        rank, world = self.accelerator.process_index, self.accelerator.num_processes
        rows = len(next(iter(batch.values())))
        return {k: v[rank * rows // world : (rank + 1) * rows // world] for k, v in batch.items()}

    def mean(self, value: float) -> float:
        """The mean of ``value`` over the processes (the global batch's loss, as logged)."""
        if self.accelerator is None:
            return value
        return float(self.accelerator.reduce(torch.tensor(value), reduction="mean"))


SINGLE_PROCESS = DataParallel()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def launch(
    fn: Callable[..., dict], args: tuple, processes: int, device: str, workdir: Path, name: str
) -> dict:
    """``fn(*args, DataParallel(accelerator))`` in ``processes`` processes under accelerate
    launch, each at this process's torch thread count; returns process 0's result."""
    workdir.mkdir(parents=True, exist_ok=True)
    job = workdir / f".data_parallel_{name.replace(' ', '_')}.pkl"
    result = job.with_suffix(".json")
    job.write_bytes(pickle.dumps((fn, args)))
    threads = torch.get_num_threads()
    command = [
        sys.executable, "-m", "accelerate.commands.launch",
        "--num_processes", str(processes), "--num_machines", "1",
        "--mixed_precision", "no", "--dynamo_backend", "no",
        "--num_cpu_threads_per_process", str(threads),
        "--main_process_ip", "127.0.0.1", "--main_process_port", str(_free_port()),
        *(["--multi_gpu"] if device == "cuda" else ["--cpu"]),
        "-m", "pipeline.data_parallel", str(job),
    ]  # fmt: skip
    try:
        done = subprocess.run(command, env={**os.environ, "OMP_NUM_THREADS": str(threads)})
        if done.returncode != 0 or not result.exists():
            raise RuntimeError(
                f"data-parallel training {name} in {processes} processes failed (exit code "
                f"{done.returncode}); their output is above"
            )
        return json.loads(result.read_text())
    finally:
        job.unlink(missing_ok=True)
        result.unlink(missing_ok=True)


def _main(job: Path) -> None:
    from accelerate import Accelerator, DistributedDataParallelKwargs

    fn, args = pickle.loads(job.read_bytes())
    accelerator = Accelerator(
        # BC's policy leaves its context encoder out of the loss: no gradient to wait for
        kwargs_handlers=[DistributedDataParallelKwargs(find_unused_parameters=True)],
    )
    result = fn(*args, DataParallel(accelerator))
    accelerator.wait_for_everyone()
    if accelerator.is_main_process:
        job.with_suffix(".json").write_text(json.dumps(result))
    accelerator.end_training()


if __name__ == "__main__":
    _main(Path(sys.argv[1]))
