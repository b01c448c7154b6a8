import os
import socket
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# the environment pytest started with, as a user's shell has it: what a `wtl` subprocess of a
# test should see (in-process calls of pipeline.cli.main set HF_HUB_OFFLINE in this process)
STARTING_ENVIRONMENT = dict(os.environ)
os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(scope="session")
def smoke_demos(tmp_path_factory):
    """The reacher demos stage at the smoke preset, run once per test session."""
    from pipeline.config import load_config
    from pipeline.runner import run

    out = tmp_path_factory.mktemp("outputs")
    config = load_config(ROOT / "stages.yaml", "smoke")
    paths = run(config, out, ["reacher_demos"], quiet=True, log=lambda *_: None)
    return config, out, paths["reacher_demos"]


@pytest.fixture(scope="session")
def smoke_pipeline(tmp_path_factory):
    """The default targets (both suites' pipelines) at the smoke preset, once per session.
    BC + SAC is not among them: its test runs it in the same outputs."""
    from pipeline.config import load_config
    from pipeline.runner import run

    out = tmp_path_factory.mktemp("pipeline")
    config = load_config(ROOT / "stages.yaml", "smoke")
    paths = run(config, out, quiet=True, log=lambda *_: None)
    return config, out, paths


def remake_stage(smoke_pipeline, name: str, output: Path, processes: int = 2) -> dict:
    """Run the smoke pipeline's stage ``name`` again into ``output`` with ``processes`` (so
    its pieces may go to processes of their own), check it made the files the pipeline's
    run made (but the card, which names the version), and return its timings."""
    from pipeline.lineage import read_lineage
    from pipeline.registry import get_stage
    from pipeline.runner import StageContext

    config, _, paths = smoke_pipeline
    spec = config.stages[name]
    registered = get_stage(spec.fn)
    inputs = {role: paths[upstream] for role, upstream in spec.deps.items()}
    output.mkdir()
    ctx = StageContext(name, "again", output, inputs, read_lineage(paths[name]), True, processes)
    registered.fn(registered.params_type(**spec.params), ctx)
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
