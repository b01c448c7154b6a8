"""The `wtl` command as a user types it: version, `python -m`, pipes, where stages.yaml is."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WTL = Path(sys.executable).parent / "wtl"


def test_version_and_python_m_agree():
    script = subprocess.run([WTL, "--version"], capture_output=True, text=True, check=True)
    module = subprocess.run(
        [sys.executable, "-m", "pipeline", "--version"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    assert script.stdout.startswith("wtl 0.") and script.stdout == module.stdout


def test_a_closed_pipe_is_not_a_traceback(smoke_pipeline):
    """`wtl results --json | head`: the reader is gone before wtl writes (here: at once)."""
    config, out, _ = smoke_pipeline
    proc = subprocess.Popen(
        [WTL, "results", "--json", "--preset", "smoke", "--out", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    proc.stdout.close()
    stderr = proc.stderr.read()
    assert proc.wait() == 0, stderr
    assert "Traceback" not in stderr and "BrokenPipe" not in stderr, stderr


def test_outside_the_project_it_says_where_it_looked(tmp_path):
    done = subprocess.run([WTL, "status"], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 2
    assert str(tmp_path / "stages.yaml") in done.stderr and "-c/--config" in done.stderr
