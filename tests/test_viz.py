"""`wtl viz`: recordings saved headless and read back with rerun's RrdReader."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest
from conftest import ROOT, free_port

from pipeline.cli import main
from pipeline.lerobot_io import StateDatasetWriter, read_columns
from pipeline.methods import method
from pipeline.viz import (
    DatasetView,
    cell_path,
    outcome_matrix,
    trial_pairs,
    write_summary_recording,
)

BIN = Path(sys.executable).parent


def read_rrd(path: Path) -> tuple[dict[str, int], dict[str, object], int]:
    """Temporal rows per entity path, the record batch of each static entity, and the
    blueprint count."""
    from rerun.experimental import RrdReader

    reader = RrdReader(path)
    rows: dict[str, int] = {}
    static: dict[str, object] = {}
    for chunk in reader.stream():
        if chunk.is_static:
            static[chunk.entity_path] = chunk.to_record_batch()
        else:
            rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    return rows, static, len(reader.blueprints())


def temporal_column(path: Path, entity: str, column: str) -> tuple[list, list]:
    """(frame_index, value) of every row of ``entity``'s ``column`` in a recording."""
    from rerun.experimental import RrdReader

    frames, values = [], []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == entity and not chunk.is_static:
            batch = chunk.to_record_batch()
            if column in batch.schema.names:
                frames += batch.column("frame_index").to_pylist()
                values += batch.column(column).to_pylist()
    return frames, values


def blueprint_views(path: Path) -> list[dict]:
    """The views of a recording's stored blueprint: class, origin and contents query."""
    from rerun.experimental import RrdReader

    reader = RrdReader(path)
    (store,) = reader.blueprints()
    views: dict[str, dict] = {}
    for chunk in reader.stream(store=store):
        if not chunk.entity_path.startswith("/view/"):
            continue
        view = views.setdefault(chunk.entity_path.split("/")[2], {"query": ["$origin/**"]})
        batch = chunk.to_record_batch()
        for column, key in (
            ("ViewBlueprint:class_identifier", "class"),
            ("ViewBlueprint:space_origin", "origin"),
            ("ViewBlueprint:display_name", "name"),
            ("ViewContents:query", "query"),
        ):
            if column in batch.schema.names:
                value = batch.column(column).to_pylist()[-1]
                view[key] = value if key == "query" else value[0]
    return list(views.values())


def query_matches(view: dict, entity: str) -> bool:
    """Whether a view's contents query (rerun's entity path filter: ``+``/``-`` rules,
    ``$origin``, a ``/**`` subtree) takes ``entity``; the last matching rule wins."""
    origin = "/" + view["origin"].strip("/")
    taken = False
    for rule in view["query"]:
        rule = rule.strip()
        sign, expr = (rule[0], rule[1:].strip()) if rule[:1] in "+-" else ("+", rule)
        expr = "/" + expr.replace("$origin", origin).strip("/")
        hit = entity == expr.removesuffix("/**") or (
            expr.endswith("/**") and entity.startswith(expr.removesuffix("**"))
        )
        if hit:
            taken = sign == "+"
    return taken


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
                "repeat_index": 0,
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
    # a cell's players carry only what they show: the 3-D scene, no plots or sketch
    rrd = tmp_path / "matrix.rrd"
    write_summary_recording(DatasetView.open(root), rrd)
    rows, static, _ = read_rrd(rrd)
    players = {e for e in [*rows, *static] if e.startswith("/cells/") and e.count("/") > 2}
    assert players and all("/scene_3d" in e for e in players), sorted(players)
    # compact: a few entities per episode, each geom of a kind in world coordinates per step
    boxes = sorted(e for e in rows if e.endswith("/trial/scene_3d/boxes"))
    assert boxes and {e.rsplit("/", 1)[1] for e in players if "/trial/" in e} <= {
        "scene_3d",
        "boxes",
        "cylinders",
        "capsules",
        "spheres",
    }
    view = DatasetView.open(root)
    trial = cells[("wrong_object", "success")][0][0]
    entity = boxes[[f"task_{int(view.value('task_id', trial))}_" in e for e in boxes].index(True)]
    frames, centers = temporal_column(rrd, entity, "Boxes3D:centers")
    from pipeline.scene_3d import scene_for

    scene = scene_for("gripper", view.task(trial).facts, view.steps(trial)["observation.state"])
    model, drawn = scene.model, scene.drawn
    members = [i for i, g in enumerate(drawn) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX]
    for t in (0, 20, len(frames) - 1):
        expected = []
        for i in members:  # the body's pose applied to the geom's local position
            b = scene.bodies.index(int(model.geom_bodyid[drawn[i]]))
            rotated = np.empty(3)
            mujoco.mju_rotVecQuat(rotated, model.geom_pos[drawn[i]], scene.quaternions[t, b])
            expected.append(scene.positions[t, b] + rotated)
        np.testing.assert_allclose(centers[frames.index(t)], expected, atol=1e-5)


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


def test_timelines_are_durations_and_episode_steps(smoke_pipeline, tmp_path):
    """Seconds from the episode's start (not a 1970 date) and the frame index."""
    _, out, _ = smoke_pipeline
    rrd = viz("reacher_demos", "--episode", "0", out=out, save=tmp_path / "e.rrd")
    from rerun.experimental import RrdReader

    chunk = next(c for c in RrdReader(rrd).stream() if c.entity_path == "/action")
    schema = chunk.to_record_batch().schema
    assert str(schema.field("timestamp").type) == "duration[ns]"
    assert str(schema.field("frame_index").type) == "int64"


def test_matrix_blueprint_gives_each_text_view_one_document(smoke_pipeline, tmp_path):
    """Rerun shows one text document per view ("Can only show one text document at a time;
    was given 21" otherwise): no view's query may take more than one."""
    _, out, _ = smoke_pipeline
    rrd = viz("reacher_rollouts", "--matrix", out=out, save=tmp_path / "m.rrd")
    rows, static, _ = read_rrd(rrd)
    documents = [
        e
        for e, batch in static.items()
        if any(c.endswith("TextDocument:text") for c in batch.schema.names)
    ]
    views = blueprint_views(rrd)
    texts = [v for v in views if v["class"] == "TextDocument"]
    assert len(texts) > 2  # the table and a list per non-empty cell
    for view in texts:
        taken = [d for d in documents if query_matches(view, d)]
        assert len(taken) == 1, (view, taken)
    # a cell's episodes: one small view per episode, each taking one episode's scene only
    players = [v for v in views if v["class"] == "2D" and "/task_" in "/" + v["origin"]]
    assert players and all(v["origin"].endswith(("trial/scene", "retrial/scene")) for v in players)
    assert "/outcome_matrix/grid/cells" in static and "/outcome_matrix/grid/headers" in static


def test_gripper_scene_in_3d_follows_the_stored_state(smoke_pipeline, tmp_path):
    """Every body with geometry is an entity posed per step; the gripper's logged position is
    the dataset's state; the geoms are the MJCF's, once each."""
    from env.gripper.observation import HAND, OBJECT_POS
    from env.gripper.pose import scene_of_task

    _, out, paths = smoke_pipeline
    episode = 1
    rrd = viz("gripper_demos", "--episode", str(episode), out=out, save=tmp_path / "g.rrd")
    rows, static, _ = read_rrd(rrd)
    view = DatasetView.open(paths["gripper_demos"])
    states, n = view.steps(episode)["observation.state"], view.length(episode)
    model, _ = scene_of_task(view.task(episode).facts)
    for body in (
        "gripper",
        "finger_left",
        "finger_right",
        "object0",
        "object1",
        "button0",
        "button1",
        "panel",
        "world",
    ):
        assert any(e.startswith(f"/scene_3d/{body}/") for e in static), body  # its geoms
    for body in ("gripper", "finger_left", "object0", "object1", "button0"):
        assert rows[f"/scene_3d/{body}"] == n, body  # a pose per step
    geoms = [e for e in static if e.startswith("/scene_3d/") and e.count("/") == 3]
    assert len(geoms) == model.ngeom - 1  # every geom but the floor plane
    frames, translations = temporal_column(rrd, "/scene_3d/gripper", "Transform3D:translation")
    logged = dict(zip(frames, translations, strict=True))
    for t in (0, n // 2, n - 1):
        np.testing.assert_allclose(logged[t][0], states[t, HAND], atol=1e-6)
    frames, translations = temporal_column(rrd, "/scene_3d/object1", "Transform3D:translation")
    logged = dict(zip(frames, translations, strict=True))
    np.testing.assert_allclose(logged[n - 1][0], states[n - 1, OBJECT_POS[1]], atol=1e-6)
    views = blueprint_views(rrd)
    assert any(v["class"] == "3D" and v["origin"] == "scene_3d" for v in views)


def test_state_setter_inverts_the_envs_state():
    """Posing the model from a state the env reported gives back the same state."""
    import mujoco

    from env.gripper.env import GripperEnv
    from env.gripper.pose import state_setter
    from env.gripper.tasks import task_suite

    _, task = task_suite()[5]
    env = GripperEnv(task)
    env.reset(seed=3)
    env.action_space.seed(3)
    for _ in range(15):
        env.step(env.action_space.sample())
    state = env.state()
    data = mujoco.MjData(env.model)
    state_setter(env.model)(data, state)
    env.data.qpos[:], env.data.mocap_pos[:] = data.qpos, data.mocap_pos
    mujoco.mj_kinematics(env.model, env.data)
    np.testing.assert_allclose(env.state(), state, atol=1e-7)
