"""Faults injected into runs: kills during `--force` replacement, two runs on one `--out`,
another host's live temp dir, leftovers of killed pulls, a full disk, bad params and files."""

import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import toy_stages  # registers the toy stages

from pipeline.cli import main
from pipeline.config import load_config
from pipeline.lineage import content_manifest, is_complete, read_lineage
from pipeline.locks import locked
from pipeline.runner import run, stage_versions

TESTS = Path(__file__).parent
FILES = toy_stages.FAULT_PIPELINE


def _write(tmp_path: Path, text: str = FILES) -> Path:
    path = tmp_path / "stages.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def _wtl(path: Path, out: Path, *args: str) -> subprocess.Popen:
    """`wtl` with the toy stages registered, in its own process."""
    script = (
        f"import sys; sys.path.insert(0, {str(TESTS)!r}); import toy_stages\n"
        "from pipeline.cli import main; sys.exit(main(sys.argv[1:]))\n"
    )
    command = [sys.executable, "-c", script, *args, "-c", str(path), "--out", str(out)]
    return subprocess.Popen(
        command,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},  # each log line as it happens
    )


def _whole(output: Path) -> bool:
    """A finished output whose files are exactly what its lineage's manifest says."""
    return is_complete(output) and content_manifest(output) == read_lineage(output)["manifest"]


def test_a_kill_during_forced_replacement_leaves_the_old_or_the_new_output(tmp_path):
    path, out = _write(tmp_path), tmp_path / "out"
    config = load_config(path)
    final = out / "files" / stage_versions(config)["files"]["version"]
    run(config, out, ["files"], quiet=True, log=lambda *_: None)
    rng, outcomes = random.Random(0), []
    for _ in range(6):
        proc = _wtl(path, out, "run", "files", "--force", "--quiet")
        time.sleep(rng.uniform(0.5, 3.0))  # python start-up, then the stage and the swap
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        # never a mix: the output there is whole (old or new), or there is none yet
        assert not final.exists() or _whole(final)
        outcomes.append(final.exists())
        run(config, out, ["files"], quiet=True, log=lambda *_: None)  # cleans, re-makes
        assert _whole(final) and not list((out / "files").glob(".tmp-*"))
    assert any(outcomes)


def test_two_runs_on_one_out_compute_each_stage_once(tmp_path):
    # slow enough that the second run (started with the first; each spends seconds importing
    # torch) finds the first inside it even on a loaded machine
    slower = toy_stages.FAULT_PIPELINE.replace("sleep_s: 1.5", "sleep_s: 6")
    path, out = _write(tmp_path, slower), tmp_path / "out"
    first = _wtl(path, out, "run", "after", "--quiet")
    second = _wtl(path, out, "run", "after", "--quiet")
    # each process imports torch and lerobot: minutes when the machine is loaded (a full
    # suite beside a training run took 120 s and more), not a hang
    logs = [p.communicate(timeout=400)[0] for p in (first, second)]
    assert [p.returncode for p in (first, second)] == [0, 0], logs
    runs = [line for log in logs for line in log.splitlines() if line.startswith("[run]")]
    assert sorted(line.split()[1] for line in runs) == ["after", "slow"]  # once each
    reused = [line for log in logs for line in log.splitlines() if "made by another run" in line]
    assert reused, logs


def test_a_runner_killed_outright_stops_its_workers_stages(tmp_path):
    # two stages at once, so they run in the pool's workers; the slow one sleeps a minute
    slower = toy_stages.FAULT_PIPELINE.replace("sleep_s: 1.5", "sleep_s: 60")
    path, out = _write(tmp_path, slower), tmp_path / "out"
    runner = _wtl(path, out, "run", "slow", "files", "-j", "2")
    for line in runner.stdout:  # the worker is inside the slow stage
        if line.startswith("[run]") and " slow " in line:
            break
    deadline = time.monotonic() + 60
    while not list((out / "slow").glob(".tmp-*")) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert list((out / "slow").glob(".tmp-*"))
    runner.kill()  # SIGKILL: no handler runs, the pool is never closed
    runner.wait()
    deadline = time.monotonic() + 30
    while list((out / "slow").glob(".tmp-*")) and time.monotonic() < deadline:
        time.sleep(0.2)
    # the orphaned worker unwound its stage within seconds (not after its minute) and
    # published nothing
    assert not list((out / "slow").glob(".tmp-*"))
    assert not [d for d in (out / "slow").iterdir() if is_complete(d)]


NESTED_JOBS = """
import os, pathlib, time
from pipeline.workers import map_jobs

def piece(marks, index, progress):
    pathlib.Path(marks, f"piece_{index}").write_text(str(os.getpid()))
    time.sleep(60)

def stage(marks):  # a stage that runs its seeds in processes of their own
    pathlib.Path(marks, "stage").write_text(str(os.getpid()))
    map_jobs(piece, [(marks, 0), (marks, 1)], processes=2)
"""


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_a_term_to_the_process_group_ends_nested_pools_within_seconds(tmp_path):
    """A TERM to a runner's process group (a script's timeout, a job scheduler) reaches the
    stage's worker and its pieces' workers together: each unwinds and exits. A worker that
    went back to wait for its next job after unwinding held its pool's close for 30 s."""
    (tmp_path / "nested_jobs.py").write_text(NESTED_JOBS)
    marks = tmp_path / "marks"
    marks.mkdir()
    script = (
        "import sys, nested_jobs\n"
        "from pipeline.workers import WorkerPool, unwind_on_sigterm\n"
        "unwind_on_sigterm()\n"
        "with WorkerPool(1) as pool:\n"
        f"    pool.submit('stage', nested_jobs.stage, {str(marks)!r})\n"
        "    pool.wait()\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path])}
    runner = subprocess.Popen([sys.executable, "-c", script], env=env, start_new_session=True)
    deadline = time.monotonic() + 120
    while len(list(marks.iterdir())) < 3 and time.monotonic() < deadline:
        time.sleep(0.1)
    pids = [int(mark.read_text()) for mark in marks.iterdir()]
    assert len(pids) == 3  # the stage's worker and both pieces' workers are in their jobs
    os.killpg(runner.pid, signal.SIGTERM)
    stopped = time.monotonic()
    runner.wait(timeout=60)
    while any(map(_running, pids)) and time.monotonic() < stopped + 60:
        time.sleep(0.1)
    assert not any(map(_running, pids))
    assert time.monotonic() - stopped < 10  # seconds, not the close's 30 s timeout


def test_a_live_temp_dir_of_another_host_is_left_alone(tmp_path):
    path, out = _write(tmp_path), tmp_path / "out"
    config = load_config(path)
    version = stage_versions(config)["slow"]["version"]
    live = out / "slow" / f".tmp-{version}-otherhost-4242"
    live.mkdir(parents=True)
    holder = subprocess.Popen(  # "the other host": a process holding the version's lock
        [
            sys.executable,
            "-c",
            "import sys, time; from pipeline.locks import locked\n"
            "with locked(sys.argv[1]):\n    print('held', flush=True); time.sleep(60)\n",
            str(out / "slow" / f".lock-{version}"),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        assert main(["gc", "-c", str(path), "--out", str(out)]) == 0
        assert live.is_dir()  # its writer holds the lock, whatever its pid means here
    finally:
        holder.kill()
        holder.wait()
    assert main(["gc", "-c", str(path), "--out", str(out)]) == 0
    assert not live.exists()


def test_leftovers_of_a_killed_pull_are_removed(tmp_path):
    path, out = _write(tmp_path), tmp_path / "out"
    leftover = out / ".tmp-pull-somehost-999999"
    (leftover / "dataset").mkdir(parents=True)
    assert main(["gc", "-c", str(path), "--out", str(out)]) == 0
    assert not leftover.exists()
    with locked(out / ".lock-pull-here-1"):  # a pull in progress keeps its staging dir
        (out / ".tmp-pull-here-1").mkdir()
        assert main(["gc", "-c", str(path), "--out", str(out)]) == 0
        assert (out / ".tmp-pull-here-1").is_dir()


@pytest.mark.parametrize(
    "stage, params, key",
    [
        ("train_policy", "{policy: bc, batch_tasks: 0}", "batch_tasks: expected int (>= 1)"),
        ("train_policy", "{policy: bc, seeds: []}", "seeds: expected a list of int (>= 0)"),
        ("train_policy", "{policy: bc, seeds: [0, 0]}", "without repeats"),
        ("train_policy", "{policy: bc, steps: -5}", "steps: expected int (>= 1)"),
        ("train_policy", "{policy: bc, snapshots: -3}", "snapshots: expected int (>= 0)"),
        ("train_policy", "{policy: foo}", "policy: expected one of 'bc', 'mil'"),
        ("train_policy", "{policy: bc, lr_schedule: cosinee}", "one of 'constant', 'cosine'"),
        ("train_policy", "{policy: bc, device: tpu}", "device: expected str (matching"),
        ("train_policy", "{policy: bc, lr: 0}", "lr: expected float (> 0)"),
        ("train_policy", "{policy: bc, ema_decay: 1}", "ema_decay: must be below 1"),
        ("train_policy", "{policy: bc, weight_decay: -1}", "weight_decay: expected float (>= 0)"),
        ("train_policy", "{policy: bc, policy_config: {hidden: [8]}}", "policy_config.hidden"),
        ("meta_test_rollouts", "{split: meta_tset}", "split: expected one of 'meta_train'"),
        ("reacher_demos", "{n_train_tasks: 0}", "n_train_tasks: expected int (>= 1)"),
        ("collect_trials", "{trials_per_task: 0}", "trials_per_task: expected int (>= 1)"),
    ],
)
def test_a_bad_param_is_one_line_and_nothing_is_written(tmp_path, capsys, stage, params, key):
    deps = {
        "train_policy": "{demos: d}",
        "meta_test_rollouts": "{demos: d}",
        "collect_trials": "{demos: d, trial_policy: d}",
        "reacher_demos": "{}",
    }[stage]
    text = (
        "stages:\n  d:\n    fn: reacher_demos\n"
        f"  s:\n    fn: {stage}\n    deps: {deps}\n    params: {params}\n"
    )
    path, out = _write(tmp_path, text), tmp_path / "out"
    assert main(["run", "-c", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{path}: stages.s.params." in err and key in err, err
    assert not out.exists()


def test_out_that_is_a_file_or_read_only_is_one_line(tmp_path, capsys):
    path = _write(tmp_path)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["run", "files", "-c", str(path), "--out", str(blocker), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(blocker) in err[0], err
    if os.geteuid() == 0:
        pytest.skip("root writes to read-only dirs; the read-only case needs another user")
    read_only = tmp_path / "ro"
    read_only.mkdir(mode=0o555)
    assert main(["run", "files", "-c", str(path), "--out", str(read_only), "--quiet"]) == 2


def test_a_full_disk_is_one_line_and_leaves_no_temp_dir(tmp_path, capsys):
    disk = tmp_path / "small"
    disk.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)], capture_output=True
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        path = _write(
            tmp_path, "stages:\n  files:\n    fn: toy_files\n    params: {n_files: 400}\n"
        )
        assert main(["run", "-c", str(path), "--out", str(disk / "out"), "--quiet"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "No space left on device" in err[0], err
        assert not list((disk / "out" / "files").glob(".tmp-*"))
    finally:
        subprocess.run(["umount", str(disk)], check=True)


def test_a_truncated_checkpoint_is_one_line_in_wtl_eval(tmp_path, capsys):
    from policies.factory import make_policy

    make_policy("wtl_bc", 12, 2).save_pretrained(tmp_path / "bc")
    weights = tmp_path / "bc" / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:100])
    argv = ["eval", f"--policy.path={tmp_path / 'bc'}", "--output_dir", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot load the checkpoint" in err[0], err


def test_duplicate_yaml_keys_are_an_error(tmp_path, capsys):
    text = "stages:\n  files:\n    fn: toy_files\n  files:\n    fn: toy_source\n"
    assert main(["status", "-c", str(_write(tmp_path, text)), "--out", str(tmp_path)]) == 2
    assert "key 'files' given twice (first on line 2)" in capsys.readouterr().err


def test_the_lineage_is_the_same_for_the_same_computation(tmp_path):
    path = _write(tmp_path, "stages:\n  a:\n    fn: toy_source\n")
    config = load_config(path)
    first = run(config, tmp_path / "one", quiet=True, log=lambda *_: None)["a"]
    second = run(config, tmp_path / "two", quiet=True, log=lambda *_: None)["a"]
    lineage = [json.loads((p / "wtl_lineage.json").read_text()) for p in (first, second)]
    assert lineage[0] == lineage[1] and "created_at" not in lineage[0]
    assert lineage[0]["manifest"] == content_manifest(first)
    assert read_lineage(first)["created_at"]  # the run's times, kept beside it


def test_two_runs_of_a_training_stage_make_identical_files(tmp_path):
    """Weights, logs and summary byte for byte; the run's wall-clock rates in wtl_run.json."""
    config = load_config(Path(__file__).resolve().parents[1] / "stages.yaml", "smoke")
    first, second = (
        run(config, tmp_path / name, ["reacher_bc"], quiet=True, log=lambda *_: None)["reacher_bc"]
        for name in ("one", "two")
    )
    assert content_manifest(first) == content_manifest(second)
    assert any(path.endswith("train_log.csv") for path in content_manifest(first))
    run_facts = read_lineage(first)
    assert run_facts["torch_threads"] >= 1  # what bit-identical training depends on
    timings = run_facts["timings"]
    assert set(timings) == {f"seed_{s}" for s in config.stages["reacher_bc"].params["seeds"]}
    assert all(t["wall_s"] > 0 and t["steps_per_s"] > 0 for t in timings.values())
