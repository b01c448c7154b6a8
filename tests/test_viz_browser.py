"""`wtl viz --serve` as a user meets it: the printed link, opened in a real headless browser,
shows the recording (not rerun's welcome screen), and a TERM leaves nothing behind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from browser import (
    BrowserDidNotStart,
    changed_fraction,
    chromium_path,
    screenshots_in_a_process,
    served,
)
from conftest import STARTING_ENVIRONMENT
from PIL import Image
from test_viz import _listening

from pipeline.viz import DatasetView, trial_pairs
from pipeline.viz_command import viewer_link

pytestmark = pytest.mark.skipif(
    chromium_path() is None or not Path("/proc/net/tcp").exists(),
    reason="needs Debian's chromium (.ci/run installs it) and Linux /proc/net",
)


def _descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (from /proc's parent links)."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier}
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_served_link_opens_the_recording_and_term_cleans_up(smoke_pipeline, tmp_path):
    _, out, paths = smoke_pipeline
    view = DatasetView.open(paths["reacher_rollouts"])
    task = int(view.value("task_id", trial_pairs(view)[0][1]))
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    viz_args = ["reacher_eval", "--task", str(task), "--preset", "smoke", "--out", str(out)]
    with served(viz_args, env={**STARTING_ENVIRONMENT, "TMPDIR": str(scratch)}) as viz:
        process, link, web, grpc = viz
        assert link == viewer_link(web, grpc)
        assert list(scratch.glob("wtl-viz-*"))  # the served recording, while serving
        welcome, shown = tmp_path / "welcome.png", tmp_path / "recording.png"
        pages = [(f"http://127.0.0.1:{web}/", welcome), (link, shown)]
        try:
            screenshots_in_a_process(pages, env=STARTING_ENVIRONMENT)
        except BrowserDidNotStart as error:
            pytest.skip(f"{error} ({chromium_path()}): cannot test in a browser here")
        welcome, shown = (
            np.asarray(Image.open(png).convert("RGB"), dtype=np.int16) for _, png in pages
        )
        # the recording's layout (three columns of views), not the viewer's welcome screen:
        # 12.5% of the pixels differ when it works (both pages are mostly white), 0 when the
        # link opens the welcome screen again
        assert changed_fraction(welcome, shown) > 0.05, tmp_path
        server = _descendants(process.pid)
        assert server
    assert not any(_alive(pid) for pid in server)  # the rerun server went with it
    assert not _listening(web) and not _listening(grpc)
    assert not list(scratch.glob("wtl-viz-*"))  # and its temporary recording
