"""The Ray executor on a local Ray cluster (127.0.0.1, 2 CPUs): the same versions and bytes as
the local executor, a stage's pieces as Ray tasks, a killed worker retried."""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import remake_stage

from pipeline.lineage import TMP_PREFIX, is_complete
from pipeline.runner import run, stage_versions

ROOT = Path(__file__).resolve().parent.parent
# one xdist worker runs them all, around one module-scoped local cluster
pytestmark = pytest.mark.xdist_group("ray")


@pytest.fixture(scope="module")
def ray_cluster():
    from pipeline import ray_executor  # sets Ray up to use this venv as it is

    ray = ray_executor.ray
    ray.init(num_cpus=2, include_dashboard=False, logging_level="WARNING")
    yield ray
    ray.shutdown()


def test_ray_workers_run_at_the_drivers_niceness_not_rays_15(ray_cluster):
    @ray_cluster.remote
    def niceness() -> int:
        return os.nice(0)

    # Ray's default (15) made every stage yield to any other job on the machine
    assert ray_cluster.get(niceness.remote()) == os.nice(0)


def _data_files(root: Path) -> dict[str, bytes]:
    """Every file a stage made, but the run's own record (times, which differ per run)."""
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.name != "wtl_run.json"
    }


def test_the_smoke_pipeline_under_ray_makes_the_local_executors_versions_and_bytes(
    ray_cluster, smoke_pipeline, tmp_path
):
    config, _, local = smoke_pipeline
    made = run(
        config, tmp_path, ["reacher_eval"], quiet=True, log=lambda *_: None, jobs=2, executor="ray"
    )
    versions = stage_versions(config)
    assert set(made) == set(config.upstream_closure(["reacher_eval"]))
    for name, path in made.items():
        assert path.name == versions[name]["version"] == local[name].name
        assert is_complete(path)
        files = _data_files(path)
        assert any(f.endswith(".parquet") or f.endswith(".json") for f in files), name
        assert files == _data_files(local[name]), name  # parquet, weights, results JSON
    assert (made["reacher_eval"] / "meta" / "wtl_results.json").is_file()


def test_a_stages_pieces_run_as_ray_tasks_and_make_the_same_files(
    ray_cluster, smoke_pipeline, tmp_path, monkeypatch
):
    """Inside a Ray task (here: a process connected to Ray) map_jobs hands pi_I's seeds'
    trials and pi_II's seeds to Ray: the same files as one process makes."""
    from pipeline import workers
    from pipeline.stages import collect_trials, train_policy

    monkeypatch.setattr(train_policy, "SPLIT_MIN_STEPS", 1)
    monkeypatch.setattr(collect_trials, "SPLIT_MIN_TRIALS", 1)
    pools = []
    real = workers._pool_for_pieces
    monkeypatch.setattr(
        workers, "_pool_for_pieces", lambda *a, **k: pools.append(real(*a, **k)) or pools[-1]
    )
    heard = [
        remake_stage(smoke_pipeline, n, tmp_path / n) for n in ("reacher_trials", "reacher_wtl")
    ]
    assert [type(p).__name__ for p in pools] == ["RayPool", "RayPool"]
    assert set(heard[1]) == {"seed_0", "seed_1"}


def _wait_for(predicate, timeout_s: float, what: str):
    deadline = time.monotonic() + timeout_s
    while (found := predicate()) is None:
        if time.monotonic() > deadline:
            raise TimeoutError(what)
        time.sleep(0.02)
    return found


def test_a_ray_worker_killed_during_the_trials_stage_is_retried(
    ray_cluster, smoke_pipeline, tmp_path
):
    """`wtl run --executor ray --ray-address` (the running cluster) as a user runs it; the
    trials stage's worker is killed (SIGKILL) while it writes: Ray runs the stage again, and
    nothing looked finished before."""
    config, out, paths = smoke_pipeline
    address = ray_cluster.get_runtime_context().gcs_address
    for name in ("reacher_demos", "reacher_wtl_trial"):  # the trials stage's inputs, made
        shutil.copytree(paths[name], tmp_path / name / paths[name].name)
    stage_root = tmp_path / "reacher_trials"
    command = [
        sys.executable, "-m", "pipeline", "run", "reacher_trials", "--preset", "smoke",
        "--out", str(tmp_path), "--executor", "ray", "--ray-address", address, "--quiet",
    ]  # fmt: skip
    proc = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:

        def writing():
            temps = list(stage_root.glob(f"{TMP_PREFIX}*")) if stage_root.is_dir() else []
            return temps[0] if temps else None

        # generous: on 2 cores shared with a training run, Ray's start took over 120 s
        temp = _wait_for(writing, 300, "the trials stage never started writing")
        pid = int(temp.name.rsplit("-", 1)[1])
        assert not any(is_complete(p) for p in stage_root.iterdir())
        os.kill(pid, signal.SIGKILL)
        output, _ = proc.communicate(timeout=300)
    finally:
        proc.kill()
    text = output.decode(errors="replace")
    assert proc.returncode == 0, text
    final = stage_root / paths["reacher_trials"].name
    assert is_complete(final)
    assert _data_files(final) == _data_files(paths["reacher_trials"])
    assert not list(stage_root.glob(f"{TMP_PREFIX}*"))  # the killed try's temp dir is gone
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # the stage was made by another process: the retry
