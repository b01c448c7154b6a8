"""Before/after ratios of the performance changes, measured in one run (issue 21).

Parts (each prints its rows; run alone on an idle machine, the ratios need it):
  threads   reacher pi_II training steps/s with 1 and 2 torch threads, alone and beside a
            CPU-bound process (``benchmarks/bench_train_step.py`` in subprocesses)
  rollouts  gripper expert episodes: gymnasium's vector-env step of every sub-env until the
            longest episode ends (before) vs stepping live episodes only (``pipeline.rollout``)
  jobs      a reduced reacher pipeline (``wtl run reacher_eval``, steps and tasks cut by the
            ``perf`` preset this script adds to a copy of stages.yaml): the old default
            (-j 1, 2 threads) and the new (-j 2, 1 thread each), alone and beside a busy process
  seeds     one training stage (reacher MAML MIL, 2 seeds x 1,500 steps) with its seeds one
            after another (-j 1) and side by side in processes of their own (-j 2); the
            weights compared byte for byte
  status    `wtl status` on an up-to-date --out: validating (cold cache) vs the cached config
  startup   a new process's import of a training stage's module, compiling from source
            (PYTHONDONTWRITEBYTECODE and no bytecode, as on a plain `uv sync` here) vs reading
            the bytecode `uv sync --compile-bytecode` wrote

Run: uv run python benchmarks/performance.py [--parts startup threads rollouts jobs seeds status]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
WTL = [sys.executable, "-m", "pipeline.cli"]


def _train_rate(threads: int, policy: str = "wtl") -> float:
    env = {**os.environ, "OMP_NUM_THREADS": str(threads)}
    out = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "bench_train_step.py"), "--steps", "150"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return float(re.search(rf"^{policy}\s+([\d.]+)", out, re.M).group(1))


@contextmanager
def neighbour(busy: bool):
    """With ``busy``, a CPU-bound process on one core, as another user's job would be."""
    process = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if busy else None
    try:
        yield
    finally:
        if process is not None:
            process.kill()
            process.wait()


def part_threads() -> None:
    print("## threads: reacher pi_II gradient steps/s (batch 100 tasks)")
    rows = {}
    for company in (False, True):
        with neighbour(company):
            for threads in (1, 2):
                rows[(company, threads)] = _train_rate(threads)
    for company in (False, True):
        one, two = rows[(company, 1)], rows[(company, 2)]
        where = "beside a busy process" if company else "alone"
        print(f"  {where:<22} 1 thread {one:7.1f}   2 threads {two:7.1f}   1/2 = {one / two:.2f}")


def _step_every_env(envs, act, tasks, seeds, max_steps):
    """Before: gymnasium's vector step, every sub-env until the longest episode ends."""
    envs.set_attr("task", list(tasks))
    obs, _ = envs.reset(seed=list(seeds))
    alive = np.ones(envs.num_envs, dtype=bool)
    steps = 0
    for t in range(max_steps):
        obs, _, terminated, truncated, _ = envs.step(act(obs, t))
        steps += envs.num_envs
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    return steps


def part_rollouts(n_tasks: int = 96, width: int = 32) -> None:
    from env.gripper.expert import GripperExpert
    from env.gripper.tasks import ARRANGEMENTS, task_suite
    from pipeline.rollout import make_vector_env, rollout

    jobs = [t.in_arrangement(a) for _, t in task_suite(0)[:n_tasks] for a in ARRANGEMENTS]
    envs = make_vector_env("wtl/Gripper-v0", width)
    times = {"before": 0.0, "after": 0.0}
    env_steps = {"before": 0, "after": 0}
    for start in range(0, len(jobs) - width + 1, width):
        batch = jobs[start : start + width]
        seeds = [1000 + start + i for i in range(width)]
        began = time.perf_counter()
        env_steps["before"] += _step_every_env(
            envs, GripperExpert(0).batch_policy(batch), batch, seeds, 50
        )
        times["before"] += time.perf_counter() - began
        began = time.perf_counter()
        episodes = rollout(envs, GripperExpert(0).batch_policy(batch), batch, seeds, 50)
        times["after"] += time.perf_counter() - began
        env_steps["after"] += sum(e.length for e in episodes)
    envs.close()
    print(f"## rollouts: {len(jobs)} gripper expert episodes, {width} envs a batch")
    for key in ("before", "after"):
        print(f"  {key:<7} {times[key]:6.1f} s   {env_steps[key]:7d} env steps")
    print(
        f"  after/before: time {times['after'] / times['before']:.2f}, "
        f"env steps {env_steps['after'] / env_steps['before']:.2f}"
    )


PERF_PRESET = {
    "reacher_demos": {"n_train_tasks": 1000, "n_val_tasks": 20, "n_test_tasks": 40},
    **{f"reacher_{name}": {"steps": 400} for name in ("bc", "mil", "mil_maml", "wtl_trial", "wtl")},
    "reacher_rollouts": {"curve_tasks": 20},
}


SEEDS_PRESET = {
    "reacher_demos": PERF_PRESET["reacher_demos"],
    "reacher_mil_maml": {"steps": 1500},
}


def _perf_config(folder: Path) -> Path:
    raw = yaml.safe_load((ROOT / "stages.yaml").read_text())
    raw.setdefault("presets", {}).update(perf=PERF_PRESET, perf_seeds=SEEDS_PRESET)
    path = folder / "stages.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def _wtl(*args: str) -> float:
    began = time.perf_counter()
    subprocess.run([*WTL, *args], cwd=ROOT, check=True, capture_output=True, text=True)
    return time.perf_counter() - began


def part_jobs() -> None:
    """The old default (one stage at a time, 2 torch threads) against the new (-j 2, one
    thread each), alone and beside a CPU-bound process."""
    settings = {"before (-j 1 --threads 2)": ("1", "2"), "after (-j 2 --threads 1)": ("2", "1")}
    took = {}
    with tempfile.TemporaryDirectory() as tmp:
        config = _perf_config(Path(tmp))
        for company in (False, True):
            with neighbour(company):
                for label, (jobs, threads) in settings.items():
                    out = f"{tmp}/{jobs}-{threads}-{company}"
                    took[(label, company)] = _wtl(
                        *("run", "reacher_eval", "-c", str(config), "--preset", "perf"),
                        *("--quiet", "--out", out, "-j", jobs, "--threads", threads),
                    )
    print("## jobs: reduced reacher pipeline (1,000 tasks, 400 steps), wtl run reacher_eval")
    for label in settings:
        alone, shared = took[(label, False)], took[(label, True)]
        print(
            f"  {label:<26} alone {alone:6.1f} s   beside a busy process {shared:6.1f} s"
            f"   ({shared / alone:.2f}x)"
        )
    before, after = (took[(label, False)] for label in settings)
    print(f"  after/before alone: {after / before:.2f}")


def part_seeds() -> None:
    """A training stage's seeds one after another against side by side (the demos made once
    and hard-linked into both output dirs, so only the training stage runs)."""
    took, weights = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        config = _perf_config(Path(tmp))
        preset = ("-c", str(config), "--preset", "perf_seeds", "--quiet")
        _wtl("run", "reacher_demos", *preset, "--out", f"{tmp}/demos")
        for jobs in ("1", "2"):
            out = Path(tmp, f"j{jobs}")
            shutil.copytree(f"{tmp}/demos", out, copy_function=os.link)
            took[jobs] = _wtl("run", "reacher_mil_maml", *preset, "--out", str(out), "-j", jobs)
            weights[jobs] = sorted(
                (p.relative_to(out).as_posix(), p.read_bytes())
                for p in (out / "reacher_mil_maml").rglob("model.safetensors")
            )
    print("## seeds: reacher MAML MIL, 2 seeds x 1,500 steps, one torch thread per process")
    print(f"  one after another (-j 1) {took['1']:6.1f} s   side by side (-j 2) {took['2']:6.1f} s")
    print(f"  ratio {took['2'] / took['1']:.2f}; weights identical: {weights['1'] == weights['2']}")


def part_status() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["WTL_CACHE_DIR"] = f"{tmp}/cache"
        args = ["status", "--out", str(ROOT / "outputs")]
        cold = _wtl(*args)
        warm = min(_wtl(*args) for _ in range(5))
        shutil.rmtree(f"{tmp}/cache")
    print("## status: `wtl status` (python -m pipeline.cli status), default preset")
    print(f"  validating (no cache) {cold:5.2f} s   cached {warm:5.2f} s (best of 5)")


def _import_s(module: str, env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import {module}"], env=env, check=True, cwd=ROOT)
    return time.perf_counter() - start


def part_startup(module: str = "pipeline.stages.train_policy", repeats: int = 3) -> None:
    """What a worker process pays before its first job: importing a training stage's module
    (torch, LeRobot) from source, as where PYTHONDONTWRITEBYTECODE is set and nothing compiled
    the environment's bytecode (a cache prefix with no files in it stands for that), against
    reading the bytecode `uv sync --compile-bytecode` wrote."""
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    with tempfile.TemporaryDirectory() as empty:
        uncached = {**env, "PYTHONPYCACHEPREFIX": empty}
        source = min(_import_s(module, uncached) for _ in range(repeats))
    cached = min(_import_s(module, env) for _ in range(repeats))
    print(f"## startup: `import {module}` in a new process (best of {repeats})")
    ratio = cached / source
    print(f"  from source {source:5.2f} s   from bytecode {cached:5.2f} s   ratio {ratio:.2f}")


PARTS = {
    "startup": part_startup,
    "threads": part_threads,
    "rollouts": part_rollouts,
    "jobs": part_jobs,
    "seeds": part_seeds,
    "status": part_status,
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--parts", nargs="*", default=list(PARTS), choices=list(PARTS))
    args = parser.parse_args()
    for name in args.parts:
        PARTS[name]()


if __name__ == "__main__":
    main()
