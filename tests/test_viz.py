"""`wtl viz`: recordings saved headless and read back with rerun's RrdReader."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, free_port

from pipeline.cli import main
from pipeline.lerobot_io import StateDatasetWriter, read_columns
from pipeline.methods import method
from pipeline.viz import DatasetView, cell_path, outcome_matrix, trial_pairs

BIN = Path(sys.executable).parent


def read_rrd(path: Path) -> tuple[dict[str, int], dict[str, object], int]:
    """Rows per entity path, the record batch of each static entity, and blueprint count."""
    from rerun.experimental import RrdReader

    reader = RrdReader(path)
    rows: dict[str, int] = {}
    static: dict[str, object] = {}
    for chunk in reader.stream():
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
        if chunk.is_static:
            static[chunk.entity_path] = chunk.to_record_batch()
    return rows, static, len(reader.blueprints())


def viz(*args: str, out: Path, save: Path) -> Path:
    code = main(["viz", *args, "--preset", "smoke", "--out", str(out), "--save", str(save)])
    assert code == 0
    return save


def text_of(batch) -> str:
    column = next(c for c in batch.schema.names if c.endswith("TextDocument:text"))
    return batch.column(column).to_pylist()[0][0]


def test_episode_recording_matches_lerobot_entity_paths(smoke_pipeline, tmp_path):
    _, out, paths = smoke_pipeline
    rrd = viz("reacher_demos", "--episode", "1", out=out, save=tmp_path / "episode.rrd")
    rows, static, blueprints = read_rrd(rrd)
    length = int(
        (read_columns(paths["reacher_demos"], ["episode_index"])["episode_index"] == 1).sum()
    )
    for entity in ("/action", "/state", "/next.reward", "/next.done", "/next.success"):
        assert rows[entity] == length, entity  # lerobot-dataset-viz's names, one row per frame
    assert rows["/scene/arm"] == length and "/episode" in static
    assert blueprints == 1
    assert "outcome" in text_of(static["/episode"])
    verified = subprocess.run([BIN / "rerun", "rrd", "verify", str(rrd)], capture_output=True)
    assert verified.returncode == 0


def test_task_recording_puts_demo_trial_retrial_side_by_side(smoke_pipeline, tmp_path):
    _, out, paths = smoke_pipeline
    view = DatasetView.open(paths["reacher_rollouts"])
    task = int(view.value("task_id", view.num_episodes - 1))
    # the scoring stage's name stands for the rollouts it scored
    rrd = viz("reacher_eval", "--task", str(task), "--seed", "1", out=out, save=tmp_path / "t.rrd")
    rows, static, blueprints = read_rrd(rrd)
    for phase in ("demo", "trial", "retrial"):
        assert rows[f"/{phase}/action"] > 0 and f"/{phase}/episode" in static
    trial, retrial = next(
        (t, r)
        for t, r in trial_pairs(view)
        if int(view.value("task_id", r)) == task and int(view.value("policy_seed", r)) == 1
    )
    assert rows["/trial/action"] == view.length(trial)
    assert rows["/retrial/action"] == view.length(retrial)
    assert "policy seed 1" in text_of(static["/task"]) and blueprints == 1


def test_matrix_counts_equal_the_datasets_labels(smoke_pipeline, tmp_path):
    _, out, paths = smoke_pipeline
    rrd = viz("reacher_rollouts", "--matrix", out=out, save=tmp_path / "m.rrd")
    rows, static, blueprints = read_rrd(rrd)
    # the labels, read independently: success of each meta-test WTL trial and its re-trial
    root = paths["reacher_rollouts"]
    keys = ["episode_index", "method", "trial_episode_index", "next.success", "snapshot_step"]
    columns = read_columns(root, keys)
    episode = columns["episode_index"]
    success = {e: bool(columns["next.success"][episode == e].any()) for e in np.unique(episode)}
    expected = np.zeros((2, 2), dtype=int)
    for e in np.unique(episode):
        first = np.flatnonzero(episode == e)[0]
        final = columns["snapshot_step"][first] == -1  # not a learning-curve snapshot's
        if columns["method"][first] == method("wtl").code and final:
            expected[int(success[int(columns["trial_episode_index"][first])]), int(success[e])] += 1
    (tensor,) = static["/outcome_matrix/counts"].column("Tensor:data").to_pylist()[0]
    assert tensor["shape"] == [2, 2] and tensor["names"] == ["phase_I", "phase_II"]
    logged = np.asarray(tensor["buffer"])
    np.testing.assert_array_equal(logged.reshape(2, 2), expected)
    table = text_of(static["/outcome_matrix/table"])
    labels = ("failure", "success")
    for i, a in enumerate(labels):
        for j, b in enumerate(labels):
            if expected[i, j]:
                assert f"[{expected[i, j]}](recording://{cell_path(a, b)})" in table
                assert f"/{cell_path(a, b)}" in static  # the cell's episode list
    assert blueprints == 1


def test_matrix_uses_the_gripper_outcome_labels(tmp_path):
    """An evaluation-shaped dataset of real gripper episodes: the expert doing the wrong or
    the right thing, labelled by the env's classifier."""
    from dataclasses import replace

    from env.gripper.tasks import task_suite
    from pipeline.rollout import make_vector_env, rollout
    from pipeline.stages.meta_test_rollouts import ROLLOUT_FEATURES, method_names
    from pipeline.suites import get_suite
    from pipeline.tasks import TaskRecord, write_tasks

    suite = get_suite("gripper")
    tasks = [t for _, t in task_suite() if t.family == "grasp"][:3]
    envs = make_vector_env(suite.env_id, 3)
    wrong = [replace(t, demo_slot=1 - t.demo_slot) for t in tasks]
    acting_on = wrong[:2] + tasks[2:]  # the wrong object in the first two trials
    trials = rollout(
        envs, suite.expert_policy(acting_on, [0, 1, 2]), tasks, [1, 2, 3], 50, suite.info_keys
    )
    retrials = rollout(
        envs, suite.expert_policy(tasks, [3, 4, 5]), tasks, [4, 5, 6], 50, suite.info_keys
    )
    root = tmp_path / "gripper_eval" / "v1"
    writer = StateDatasetWriter(
        root, "wtl/gripper_eval", suite.fps, suite.features(ROLLOUT_FEATURES), suite.robot_type
    )
    records = []
    for i, task in enumerate(tasks):
        record = TaskRecord(i, "meta_test", task.to_dict(), f"task {i}")
        for name, episode in (("wtl_trial", trials[i]), ("wtl", retrials[i])):
            n = episode.length
            extra = {
                "method": method(name).code,
                "phase": 1 + int(name == "wtl"),
                "policy_seed": 0,
                "snapshot_step": -1,
                "cond_episode_index": 0,
                "trial_episode_index": record.episodes[0] if name == "wtl" else -1,
            }
            record.episodes.append(writer.num_episodes)
            columns = {k: np.full((n, 1), v, dtype=np.int64) for k, v in extra.items()}
            columns["episode_return"] = np.full((n, 1), episode.ret, dtype=np.float32)
            writer.add_episode(
                suite.episode_frames(episode, record, 0, **columns), record.description
            )
        records.append(record)
    writer.finalize()
    write_tasks(root, suite.env_id, records, kind="evaluation_rollouts", methods=method_names())
    labels, counts, cells = outcome_matrix(DatasetView.open(root))
    assert labels == ("missed_object", "wrong_object", "success")
    assert counts[1, 2] == 2 and counts[2, 2] == 1 and counts.sum() == 3
    assert len(cells[("wrong_object", "success")]) == 2


def test_bad_requests_name_the_problem_and_leave_no_file(smoke_pipeline, tmp_path, capsys):
    _, out, _ = smoke_pipeline
    target = tmp_path / "never.rrd"
    code = main(
        [
            "viz",
            "reacher_eval",
            "--task",
            "99999",
            "--preset",
            "smoke",
            "--out",
            str(out),
            "--save",
            str(target),
        ]
    )
    assert code == 2 and "task 99999" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())  # no partial recording
    code = main(
        ["viz", "no_such_stage", "--preset", "smoke", "--out", str(out), "--save", str(target)]
    )
    assert code == 2 and "no_such_stage" in capsys.readouterr().err


def _listening(port: int) -> list[str]:
    """Local addresses listening on ``port`` (from /proc/net/tcp and tcp6)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.split(":")
            if state == "0A" and int(hex_port, 16) == port:
                found.append(address)
    return found


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc/net")
def test_serve_binds_loopback_only(smoke_pipeline):
    _, out, _ = smoke_pipeline
    web, grpc = free_port(), free_port()
    process = subprocess.Popen(
        [
            BIN / "wtl",
            "viz",
            "reacher_demos",
            "--episode",
            "0",
            "--preset",
            "smoke",
            "--out",
            str(out),
            "--serve",
            "--web-port",
            str(web),
            "--grpc-port",
            str(grpc),
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (_listening(web) and _listening(grpc)):
            assert process.poll() is None, process.stdout.read().decode()
            time.sleep(0.5)
        for port in (web, grpc):
            addresses = _listening(port)
            assert addresses == ["0100007F"], (port, addresses)  # 127.0.0.1, nothing else
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=30)


def test_scoring_stage_writes_a_summary_recording_on_request(smoke_pipeline, tmp_path):
    import yaml

    from pipeline.config import load_config
    from pipeline.runner import run

    config, out, paths = smoke_pipeline
    raw = yaml.safe_load((ROOT / "stages.yaml").read_text())
    preset = dict(raw["presets"]["smoke"])
    preset["reacher_eval"] = {**preset.get("reacher_eval", {}), "summary_recording": True}
    raw["presets"]["smoke_summary"] = preset
    stages = tmp_path / "stages.yaml"
    stages.write_text(yaml.safe_dump(raw))
    summary_config = load_config(stages, "smoke_summary")
    # same out dir: the rollouts are up to date, only the scoring runs again
    ran = []
    evaluated = run(summary_config, out, ["reacher_eval"], quiet=True, log=ran.append)
    assert [line.split()[1] for line in ran if line.startswith("[run]")] == ["reacher_eval"]
    root = evaluated["reacher_eval"]
    assert root != paths["reacher_eval"]
    assert evaluated["reacher_rollouts"] == paths["reacher_rollouts"]
    rows, static, blueprints = read_rrd(root / "summary.rrd")
    _, counts, _ = outcome_matrix(DatasetView.open(paths["reacher_rollouts"]))
    (tensor,) = static["/outcome_matrix/counts"].column("Tensor:data").to_pylist()[0]
    np.testing.assert_array_equal(np.reshape(tensor["buffer"], counts.shape), counts)
    assert blueprints == 1
