"""Our datasets open in LeRobot's own tools, not only in its loader."""

import subprocess
import sys
from pathlib import Path

BIN = Path(sys.executable).parent


def test_demos_open_in_stock_lerobot_dataset_viz(smoke_demos, tmp_path):
    _, _, root = smoke_demos
    subprocess.run(
        [
            BIN / "lerobot-dataset-viz",
            "--repo-id",
            "wtl/reacher_demos",
            "--root",
            str(root),
            "--episode-index",
            "1",
            "--save",
            "1",
            "--output-dir",
            str(tmp_path),
            "--num-workers",
            "0",
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    (recording,) = tmp_path.glob("*.rrd")
    verified = subprocess.run(
        [BIN / "rerun", "rrd", "verify", str(recording)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert verified.returncode == 0, verified.stderr
    stats = subprocess.run(
        [BIN / "rerun", "rrd", "stats", str(recording)],
        capture_output=True,
        text=True,
        timeout=60,
    ).stdout
    rows = int(next(line for line in stats.splitlines() if line.startswith("num_rows")).split()[-1])
    assert rows >= 50  # one episode of 50 frames made it into the recording
