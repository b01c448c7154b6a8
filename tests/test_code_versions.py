"""Exact versions: a stage is stale exactly when code or data its computation reaches changed.

Each test edits a file of a temporary copy of the project tree and asks the copy's own
`wtl status` (in a fresh process, so the copy's modules are the ones imported) which stages
are stale and why, against outputs recorded at the versions from before the edit.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest
from conftest import ROOT

TREE = ("pipeline", "policies", "env", "data_cards")

EDITS = {
    "nothing": ("pipeline/plots.py", ""),
    "mjcf": ("env/gripper/assets/gripper_scene.xml", "<!-- edited -->\n"),
    "expert": ("env/gripper/expert.py", "\n# edited\n"),
    "plots": ("pipeline/plots.py", "\n# restyled\n"),
    "statistics": ("pipeline/statistics.py", "\n# another interval\n"),
    "protocol": ("pipeline/meta_test.py", "\n# edited\n"),
}

# Records a finished-looking output (its lineage) for every stage at its current version,
# then, per edit: applies it, asks `status`, reverts it. One process: hashing reads the files
# from disk each time, so an edit needs no fresh import.
SCRIPT = """
import json, sys
from pathlib import Path
from pipeline.config import load_config
from pipeline.lineage import version_dir, write_lineage
from pipeline.runner import stage_versions, status
out, edits = Path(sys.argv[1]), json.loads(sys.argv[2])
config = load_config("stages.yaml")
for name, facts in stage_versions(config).items():
    spec = config.stages[name]
    inputs = {r: {"stage": u, "version": facts["inputs"][r]} for r, u in spec.deps.items()}
    path = version_dir(out, name, facts["version"])
    path.mkdir(parents=True)
    write_lineage(path, spec.output, {**facts, "inputs": inputs, "stage": name})
found = {}
for label, (file, text) in edits.items():
    original = Path(file).read_text()
    Path(file).write_text(original + text)
    rows = status(config, out)
    Path(file).write_text(original)
    found[label] = {r.stage: [r.state, list(r.reasons)] for r in rows}
print(json.dumps(found))
"""


@pytest.fixture(scope="module")
def after_edit(tmp_path_factory) -> dict[str, dict[str, tuple[str, list[str]]]]:
    """Per edit of ``EDITS``: each stage's state and reasons in the edited copy."""
    tmp = tmp_path_factory.mktemp("code_versions")
    root = tmp / "project"
    for name in TREE:
        shutil.copytree(ROOT / name, root / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "stages.yaml", root / "stages.yaml")
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp / "outputs"), json.dumps(EDITS)],
        cwd=root,  # the copy's packages come first on sys.path
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


def _stale(rows) -> set[str]:
    return {name for name, (state, _) in rows.items() if state == "stale"}


def test_nothing_edited_nothing_stale(after_edit):
    rows = after_edit["nothing"]
    assert _stale(rows) == set() and {state for state, _ in rows.values()} == {"up to date"}


def test_editing_the_gripper_mjcf_makes_exactly_the_gripper_stages_stale(after_edit):
    rows = after_edit["mjcf"]
    assert _stale(rows) == {name for name in rows if name.startswith("gripper_")}
    assert rows["gripper_demos"][1] == ["code changed"]
    assert rows["gripper_bc"][1] == ["upstream gripper_demos changed"]


def test_editing_the_gripper_expert_leaves_every_reacher_stage_up_to_date(after_edit):
    rows = after_edit["expert"]
    assert _stale(rows) == {name for name in rows if name.startswith("gripper_")}
    assert all(state == "up to date" for name, (state, _) in rows.items() if "reacher" in name)


def test_editing_the_plots_makes_only_the_scoring_stages_stale(after_edit):
    rows = after_edit["plots"]
    assert _stale(rows) == {"reacher_eval", "gripper_eval", "gripper_bc_sac", "metaworld_eval"}
    assert all(rows[name][1] == ["code changed"] for name in _stale(rows))


def test_editing_the_interval_method_reruns_no_episode(after_edit):
    rows = after_edit["statistics"]
    assert _stale(rows) == {"reacher_eval", "gripper_eval", "gripper_bc_sac", "metaworld_eval"}


def test_editing_the_protocol_reruns_the_rollouts_and_what_reads_them(after_edit):
    rows = after_edit["protocol"]
    # the trial stages roll out with its batch policy too; training stages are untouched
    assert {"reacher_rollouts", "gripper_rollouts", "gripper_trials"} <= _stale(rows)
    assert not {n for n in _stale(rows) if n.endswith(("_bc", "_mil", "_mil_maml", "_demos"))}
