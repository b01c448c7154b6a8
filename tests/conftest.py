from __future__ import annotations

import os
import socket
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from pipeline.runner import StageContext

ROOT = Path(__file__).resolve().parents[1]
# the environment pytest started with, as a user's shell has it: what a `wtl` subprocess of a
# test should see (in-process calls of pipeline.cli.main set HF_HUB_OFFLINE in this process)
STARTING_ENVIRONMENT = dict(os.environ)
os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).parent))


def smoke_outputs(tmp_path_factory) -> Path:
    """The outputs dir every smoke-preset fixture runs its stages into, one per test session.
    Under pytest-xdist each worker's fixtures run into the same dir, and the runner's stage
    locks (what lets two `wtl run` share one ``--out``) make each stage once for all workers
    instead of once per worker. A test that changes what is in it works on a copy."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the session's pytest-N/, above each worker's popen-gwN/
    out = base / "smoke_outputs"
    out.mkdir(exist_ok=True)
    return out


@pytest.fixture(scope="session")
def smoke_demos(tmp_path_factory):
    """The reacher demos stage at the smoke preset, made once per test session."""
    from pipeline.config import load_config
    from pipeline.runner import run

    out = smoke_outputs(tmp_path_factory)
    config = load_config(ROOT / "stages.yaml", "smoke")
    paths = run(config, out, ["reacher_demos"], quiet=True, log=lambda *_: None)
    return config, out, paths["reacher_demos"]


@pytest.fixture(scope="session")
def smoke_pipeline(tmp_path_factory):
    """The default targets (both suites' pipelines) at the smoke preset, once per session.
    BC + SAC is not among them: its test runs it in the same outputs."""
    from pipeline.config import load_config
    from pipeline.runner import run

    out = smoke_outputs(tmp_path_factory)
    config = load_config(ROOT / "stages.yaml", "smoke")
    paths = run(config, out, quiet=True, log=lambda *_: None)
    return config, out, paths


# the gripper with the scene camera at a few steps, on the vision_cpu preset's wiring
# (stages.yaml): 1 meta-train and 1 meta-test object set, 4 keypoints (8 numbers after the
# 25-D state); appended to stages.yaml's presets
CAMERA_PRESET = "camera_tiny"
KEYPOINTS = 4
_DIMS = [*range(7), *range(25, 25 + 2 * KEYPOINTS)]
_CAMERA_TINY = f"""
  {CAMERA_PRESET}:
    gripper_demos: {{images: true, extra_train_tasks: 0, train_sets: 1, val_sets: 0,
                    test_sets: 1, batch_envs: 8}}
    gripper_keypoint_encoder: {{keypoints: {KEYPOINTS}, channels: 8, target_size: 16,
                               steps: 10, batch_windows: 4, log_every: 5, pose_weight: 1.0}}
    gripper_bc: &tiny
      {{steps: 10, batch_tasks: 4, seeds: [0], snapshots: 1, log_every: 5,
       deps: {{demos: gripper_keypoint_demos}},
       policy_config: {{<<: *gripper_policy, state_dims: {_DIMS}}}}}
    gripper_mil: {{<<: *tiny, policy_config: {{<<: *gripper_policy, state_dims: {_DIMS},
                  demo_embedding: temporal_conv}}}}
    gripper_wtl_trial: {{<<: *tiny, policy_config: {{<<: *gripper_policy, state_dims: {_DIMS},
                        demo_embedding: temporal_conv}}}}
    gripper_trials: {{trials_per_task: 1, batch_envs: 8,
                     deps: {{demos: gripper_keypoint_demos,
                            trial_policy: gripper_wtl_trial_of_mil}}}}
    gripper_wtl:
      <<: *tiny
      policy_config: {{<<: *gripper_policy, state_dims: {_DIMS}, demo_embedding: temporal_conv,
                      trial_embedding: temporal_conv, use_trial_success: true}}
    gripper_rollouts: {{n_tasks: 2, curve_tasks: 1, batch_envs: 4,
                       deps: {{demos: gripper_keypoint_demos, mil_maml: null,
                              wtl_trial: gripper_wtl_trial_of_mil}}}}
"""


@pytest.fixture(scope="session")
def camera_demos(tmp_path_factory):
    """The gripper demos with the scene camera (``CAMERA_PRESET``), once per session: the
    images test and the keypoint pipeline share them (both in xdist group "camera").
    Returns the config, the outputs dir, the dataset and this thread's scheduling policy
    from before the run (the AV1 encoder must not change it)."""
    from pipeline.config import load_config
    from pipeline.runner import run

    folder = tmp_path_factory.mktemp("camera")
    text = (ROOT / "stages.yaml").read_text().rstrip()
    assert text.splitlines()[-1].startswith("    "), "stages.yaml must end with its presets"
    (folder / "stages.yaml").write_text(text + "\n" + _CAMERA_TINY)
    config = load_config(folder / "stages.yaml", CAMERA_PRESET)
    scheduling = os.sched_getscheduler(0)
    # two processes: recorded in pieces and merged, as the vision_cpu preset records them
    made = run(config, folder / "out", ["gripper_demos"], quiet=True, log=lambda *_: None, jobs=2)
    return config, folder / "out", made["gripper_demos"], scheduling


def run_stage_again(
    smoke_pipeline,
    name: str,
    output: Path,
    processes: int = 2,
    inputs: dict[str, Path] | None = None,
    **params,
) -> StageContext:
    """Run the smoke pipeline's stage ``name`` again into ``output`` (made here) on its
    inputs and ``inputs`` (role: path), with its params but for ``params``; return the
    stage's context."""
    from pipeline.lineage import read_lineage
    from pipeline.registry import get_stage
    from pipeline.runner import StageContext

    config, _, paths = smoke_pipeline
    spec = config.stages[name]
    registered = get_stage(spec.fn)
    inputs = {**{role: paths[up] for role, up in spec.deps.items()}, **(inputs or {})}
    output.mkdir()
    ctx = StageContext(name, "again", output, inputs, read_lineage(paths[name]), True, processes)
    registered.fn(registered.params_type(**{**spec.params, **params}), ctx)
    return ctx


def remake_stage(smoke_pipeline, name: str, output: Path, processes: int = 2) -> dict:
    """Run the smoke pipeline's stage ``name`` again into ``output`` with ``processes`` (so
    its pieces may go to processes of their own), check it made the files the pipeline's
    run made (but the card, which names the version), and return its timings."""
    _, _, paths = smoke_pipeline
    ctx = run_stage_again(smoke_pipeline, name, output, processes)
    made = [p.relative_to(output) for p in output.rglob("*") if p.is_file()]
    differ = [f for f in made if (output / f).read_bytes() != (paths[name] / f).read_bytes()]
    assert made and set(map(str, differ)) <= {"README.md", "meta/wtl_card.json"}, (name, differ)
    return ctx.timings


def free_port() -> int:
    """A TCP port free on loopback now (for servers tests start)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def user_env() -> dict[str, str]:
    """A copy of the environment pytest started with."""
    return dict(STARTING_ENVIRONMENT)
