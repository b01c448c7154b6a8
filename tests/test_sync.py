"""`wtl push` / `wtl pull` against real remotes: a local git repository with git-lfs, and
olah serving that repository through the hub's HTTP API on 127.0.0.1 (read path)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, free_port

from pipeline.config import load_config
from pipeline.dataset_files import manifest
from pipeline.remotes import SyncError, redact
from pipeline.runner import run, status
from pipeline.sync import pull, push

BIN = Path(sys.executable).parent
OLAH_VENV = ROOT / ".venv-olah"
REPO_ID = "alice/wtl-reacher-demos"  # not the repo id a stage renders its card with


def git_remote(path: Path) -> Path:
    """A non-bare repository that accepts pushes to its checked-out branch (olah reads those)."""
    path.mkdir(parents=True)
    subprocess.run(["git", "init", "-q", "-b", "main", str(path)], check=True)
    subprocess.run(
        ["git", "-C", str(path), "config", "receive.denyCurrentBranch", "updateInstead"], check=True
    )
    return path


def tags(remote: Path) -> dict[str, str]:
    done = subprocess.run(
        ["git", "-C", str(remote), "show-ref", "--tags"], capture_output=True, text=True
    )
    return {
        ref.split("/")[-1]: sha for sha, ref in (line.split() for line in done.stdout.splitlines())
    }


@pytest.fixture(scope="module")
def two_versions(tmp_path_factory):
    """The smoke reacher demos twice: seed 0 (the smoke preset) and seed 1 (another preset)."""
    base = tmp_path_factory.mktemp("versions")
    raw = yaml.safe_load((ROOT / "stages.yaml").read_text())
    smoke = raw["presets"]["smoke"]
    raw["presets"]["smoke_seed1"] = {
        **smoke,
        "reacher_demos": {**smoke["reacher_demos"], "seed": 1},
    }
    stages = base / "stages.yaml"
    stages.write_text(yaml.safe_dump(raw))
    configs = [load_config(stages, "smoke"), load_config(stages, "smoke_seed1")]
    out = base / "out"
    roots = [
        run(c, out, ["reacher_demos"], quiet=True, log=lambda *_: None)["reacher_demos"]
        for c in configs
    ]
    assert roots[0].name != roots[1].name
    return configs, out, roots


def content_files(root: Path) -> dict:
    """Every file's digest (sha256) but the card's, which a push renders for its repo."""
    return {path: digest for path, digest in manifest(root).items() if path != "README.md"}


def test_round_trip_of_two_versions_is_byte_identical_and_up_to_date(two_versions, tmp_path):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    for config in configs:
        message = push(config, out, "reacher_demos", REPO_ID, str(remote))
        assert "pushed" in message
    assert {roots[0].name, roots[1].name, "v3.0"} <= set(tags(remote))
    fresh = tmp_path / "collaborator"
    for config, root in zip(configs, roots, strict=True):
        placed, report = pull(config, fresh, REPO_ID, root.name, str(remote))
        assert placed == fresh / "reacher_demos" / root.name and "up to date" in report
        assert content_files(placed) == content_files(root)
        card = "README.md"
        assert sorted(p.name for p in placed.rglob("*")) == sorted(p.name for p in root.rglob("*"))
        pushed, local = (placed / card).read_text(), (root / card).read_text()
        assert f'LeRobotDataset("{REPO_ID}"' in pushed and REPO_ID not in local
        for part in ("pretty_name:", "## Limitations", "## Citation", "@inproceedings{zhou2020"):
            assert part in pushed, part
        (line,) = [s for s in status(config, fresh) if s.stage == "reacher_demos"]
        assert line.state == "up to date"
    assert not list(fresh.glob(".tmp-*")) and not list(out.glob(".tmp-*"))


def test_same_content_again_is_a_no_op_and_different_content_is_refused(two_versions, tmp_path):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    before = tags(remote)
    assert "nothing sent" in push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    assert tags(remote) == before
    # the same version with other bytes (here: edited task facts) must not replace what is
    # published
    edited = tmp_path / "edited"
    shutil.copytree(out, edited)
    facts = edited / "reacher_demos" / roots[0].name / "meta" / "wtl_tasks.json"
    facts.write_text(facts.read_text() + "\n")
    with pytest.raises(SyncError, match="different content.*wtl_tasks.json"):
        push(configs[0], edited, "reacher_demos", REPO_ID, str(remote))
    assert tags(remote) == before


@pytest.mark.parametrize("damage", ["data file", "episodes table"])
def test_incomplete_dataset_is_refused_before_anything_is_sent(two_versions, tmp_path, damage):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    broken = tmp_path / "broken"
    shutil.copytree(out, broken)
    root = broken / "reacher_demos" / roots[0].name
    victim = (
        next(root.glob("data/*/*.parquet")) if damage == "data file" else root / "meta" / "episodes"
    )
    shutil.rmtree(victim) if victim.is_dir() else victim.unlink()
    with pytest.raises(SyncError, match="not a complete dataset"):
        push(configs[0], broken, "reacher_demos", REPO_ID, str(remote))
    assert tags(remote) == {}  # nothing reached the remote


def test_tampered_remote_file_is_caught_and_never_placed(two_versions, tmp_path):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    # flip a byte of one LFS object on the remote (the data parquet)
    data_file = next(roots[0].glob("data/*/*.parquet"))
    oid = manifest(roots[0])[data_file.relative_to(roots[0]).as_posix()].sha256
    stored = remote / ".git" / "lfs" / "objects" / oid[:2] / oid[2:4] / oid
    stored.chmod(0o644)
    content = bytearray(stored.read_bytes())
    content[100] ^= 0xFF
    stored.write_bytes(bytes(content))
    fresh = tmp_path / "collaborator"
    with pytest.raises(SyncError, match=data_file.name):
        pull(configs[0], fresh, REPO_ID, roots[0].name, str(remote))
    assert not (fresh / "reacher_demos").exists() and not list(fresh.glob(".tmp-*"))


def test_credentials_stay_out_of_messages(two_versions, tmp_path, monkeypatch):
    assert "s3cret" not in redact("https://user:s3cret@example.org/datasets/x")
    assert "s3cret" not in redact("https://example.org/x?token=s3cret&y=1")
    configs, out, _ = two_versions
    monkeypatch.setenv("HF_TOKEN", "hf_s3cret_token")
    message = push(configs[0], out, "reacher_demos", REPO_ID, str(git_remote(tmp_path / "r")))
    assert "s3cret" not in message


# -- the hub's read path, through olah ---------------------------------------------------------
def wtl_cli(*args: str, config, out: Path, env: dict) -> subprocess.CompletedProcess:
    """The wtl command in its own process (HF_ENDPOINT must be set before the hub client loads)."""
    command = [
        BIN / "wtl",
        *args,
        "--preset",
        config.preset,
        "--out",
        str(out),
        "-c",
        str(config.path),
    ]
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)


def _olah_cli() -> Path:
    cli = OLAH_VENV / "bin" / "olah-cli"
    if not cli.exists():  # .ci/run makes it; on a fresh dev machine, make it here (PyPI only)
        uv = shutil.which("uv") or str(BIN / "uv")
        subprocess.run([uv, "venv", "-q", "--python", "3.12", str(OLAH_VENV)], check=True)
        subprocess.run(
            [
                uv,
                "pip",
                "install",
                "-q",
                "--python",
                str(OLAH_VENV / "bin" / "python"),
                "-r",
                str(ROOT / "tests" / "servers" / "olah-requirements.txt"),
            ],
            check=True,
        )
    return cli


@pytest.fixture
def olah(tmp_path):
    """olah in offline mode on 127.0.0.1, serving git repos under mirrors/datasets/<org>/<name>."""
    mirrors, port = tmp_path / "mirrors", free_port()
    config = tmp_path / "olah.toml"
    config.write_text(
        f'[basic]\nhost = "127.0.0.1"\nport = {port}\nrepos-path = "{tmp_path / "cache"}"\n'
        f'mirrors-path = ["{mirrors}"]\n\n[accessibility]\noffline = true\n'
    )
    process = subprocess.Popen(
        [str(_olah_cli()), "-c", str(config)],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            assert process.poll() is None, "olah exited"
            time.sleep(0.2)
        yield mirrors, f"http://127.0.0.1:{port}"
    finally:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=30)


def test_pull_through_the_hub_api_loads_in_stock_lerobot(two_versions, olah, tmp_path, user_env):
    configs, out, roots = two_versions
    mirrors, endpoint = olah
    remote = git_remote(mirrors / "datasets" / REPO_ID)
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    env = {
        **user_env,
        "HF_ENDPOINT": endpoint,
        "HF_HUB_DISABLE_PROGRESS_BARS": "1",
    }
    fresh = tmp_path / "collaborator"
    pulled = wtl_cli(
        "pull", REPO_ID, "--revision", roots[0].name, config=configs[0], out=fresh, env=env
    )
    assert pulled.returncode == 0, pulled.stderr
    assert "verified" in pulled.stdout and endpoint in pulled.stdout
    placed = fresh / "reacher_demos" / roots[0].name
    assert content_files(placed) == content_files(roots[0])
    assert f'LeRobotDataset("{REPO_ID}"' in (placed / "README.md").read_text()
    assert not (fresh / "reacher_demos" / roots[0].name / ".gitattributes").exists()
    stock_root = str(tmp_path / "stock")
    script = (
        "from lerobot.datasets.lerobot_dataset import LeRobotDataset\n"
        f"ds = LeRobotDataset({REPO_ID!r}, revision={roots[0].name!r}, root={stock_root!r})\n"
        "print(ds.num_episodes, len(ds), tuple(ds[0]['observation.state'].shape))\n"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=300
    )
    assert loaded.returncode == 0, loaded.stderr[-2000:]
    episodes, frames, shape = loaded.stdout.strip().split(maxsplit=2)
    info = json.loads((roots[0] / "meta" / "info.json").read_text())
    assert (int(episodes), int(frames)) == (info["total_episodes"], info["total_frames"])
    assert shape == "(12,)"


def test_hub_push_to_a_read_only_server_fails_cleanly(two_versions, olah, tmp_path, user_env):
    """olah implements only the hub's read API: the real client's write calls reach a real
    server and are refused; we report that and nothing else happens."""
    configs, out, _ = two_versions
    _, endpoint = olah
    env = {**user_env, "HF_ENDPOINT": endpoint, "HF_TOKEN": "hf_s3cret"}
    pushed = wtl_cli(
        "push", "reacher_demos", "--repo-id", REPO_ID, config=configs[0], out=out, env=env
    )
    assert pushed.returncode == 2 and "refused" in pushed.stderr, pushed.stderr[-2000:]
    assert "s3cret" not in pushed.stderr + pushed.stdout


# -- a remote is untrusted input ---------------------------------------------------------------
def _git(repo: Path, *args: str, stdin: str | None = None) -> str:
    done = subprocess.run(
        ["git", "-C", str(repo), *args], input=stdin, capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


def _retag(remote: Path, tag: str, top_tree: str) -> None:
    """Point ``tag`` at a new commit of ``top_tree`` (what a hostile remote can do)."""
    commit = _git(remote, "commit-tree", top_tree, "-p", tag, "-m", "swapped")
    _git(remote, "tag", "-f", tag, commit)


def _tree_with(remote: Path, tag: str, extra: str) -> str:
    """The tag's top-level tree plus one more raw ``git mktree`` entry."""
    entries = _git(remote, "ls-tree", tag)
    return _git(remote, "mktree", stdin=entries + "\n" + extra + "\n")


def test_a_remote_path_climbing_out_of_the_pull_is_refused_and_nothing_written(
    two_versions, tmp_path
):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    # a tree whose entries are named "..": the path ../../../evil below the staging dir
    blob = _git(remote, "hash-object", "-w", "--stdin", stdin="pwned")
    tree = _git(remote, "mktree", stdin=f"100644 blob {blob}\tevil\n")
    for _ in range(2):
        tree = _git(remote, "mktree", stdin=f"040000 tree {tree}\t..\n")
    _retag(remote, roots[0].name, _tree_with(remote, roots[0].name, f"040000 tree {tree}\t.."))
    fresh = tmp_path / "area" / "collaborator"
    with pytest.raises(SyncError, match="refusing the remote's path '../../../evil'"):
        pull(configs[0], fresh, REPO_ID, roots[0].name, str(remote))
    written = [p for p in tmp_path.rglob("evil")]
    assert written == [] and not (fresh / "reacher_demos").exists()
    assert not list(fresh.glob(".tmp-*"))


def test_a_symlink_on_the_remote_is_refused(two_versions, tmp_path):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    link = _git(remote, "hash-object", "-w", "--stdin", stdin=str(tmp_path / "target"))
    _retag(remote, roots[0].name, _tree_with(remote, roots[0].name, f"120000 blob {link}\tlink"))
    with pytest.raises(SyncError, match="'link' is a blob of mode 120000"):
        pull(configs[0], tmp_path / "fresh", REPO_ID, roots[0].name, str(remote))
    assert not (tmp_path / "fresh" / "reacher_demos").exists()


def _publish_edited(remote: Path, root: Path, tmp: Path, edit) -> str:
    """Publish an edited copy of the dataset ``root`` under its own version tag, moving the
    tag (bypassing push's checks, as a hostile or careless remote may)."""
    from pipeline.remotes.git_lfs import GitLfsRemote

    copy = tmp / "edited" / root.name
    shutil.copytree(root, copy)
    edit(copy)
    backend = GitLfsRemote(str(remote))
    _git(remote, "tag", "-d", root.name)
    backend.publish(copy, root.name, "edited")
    return root.name


def _lineage_of(copy: Path) -> tuple[Path, dict]:
    path = copy / "meta" / "wtl_lineage.json"
    return path, json.loads(path.read_text())


def test_a_lineage_naming_a_path_outside_out_is_refused(two_versions, tmp_path):
    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")

    def escape(copy: Path) -> None:
        path, lineage = _lineage_of(copy)
        path.write_text(json.dumps({**lineage, "stage": "../../X"}))

    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    tag = _publish_edited(remote, roots[0], tmp_path, escape)
    fresh = tmp_path / "area" / "collaborator"
    with pytest.raises(SyncError, match="names stage '../../X', not a stage of"):
        pull(configs[0], fresh, REPO_ID, tag, str(remote))
    assert not (tmp_path / "area" / "X").exists() and not (tmp_path / "X").exists()
    assert not list(fresh.glob(".tmp-*"))


def test_content_swapped_behind_a_moved_tag_is_refused(two_versions, tmp_path):
    from pipeline.lineage import content_manifest

    configs, out, roots = two_versions
    remote = git_remote(tmp_path / "remote")
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    mine = tmp_path / "mine"
    placed, _ = pull(configs[0], mine, REPO_ID, roots[0].name, str(remote))

    def swap_facts(copy: Path) -> None:
        (copy / "meta" / "wtl_tasks.json").write_text("[]\n")

    _publish_edited(remote, roots[0], tmp_path / "a", swap_facts)
    # the lineage's manifest no longer matches: caught on a first pull anywhere
    with pytest.raises(SyncError, match="manifest its lineage promises: meta/wtl_tasks.json"):
        pull(configs[0], tmp_path / "fresh", REPO_ID, roots[0].name, str(remote))

    def swap_consistently(copy: Path) -> None:
        swap_facts(copy)
        path, lineage = _lineage_of(copy)
        path.write_text(json.dumps({**lineage, "manifest": content_manifest(copy)}))

    _publish_edited(remote, roots[0], tmp_path / "b", swap_consistently)
    # a consistent swap: where this --out pulled the tag before, the moved tag is refused
    shutil.rmtree(placed)
    with pytest.raises(SyncError, match="the tag moved"):
        pull(configs[0], mine, REPO_ID, roots[0].name, str(remote))
    assert not placed.exists()


def test_temporary_clones_never_hold_the_remote_url(two_versions, tmp_path):
    from pipeline.remotes.git_lfs import GitLfsRemote

    remote = git_remote(tmp_path / "remote")
    backend = GitLfsRemote(f"file://user:p@ss{'@'}word@localhost{remote}")
    assert "p@ss" not in str(backend) and "word" not in str(backend)
    work = backend._workdir()
    try:
        assert str(remote) not in (work / ".git" / "config").read_text()
    finally:
        shutil.rmtree(work)
    # a clone a killed process left behind goes with the next one made
    leftover = Path(tempfile.gettempdir()) / "wtl-git-999999999-left"
    leftover.mkdir(exist_ok=True)
    shutil.rmtree(GitLfsRemote(str(remote))._workdir())
    assert not leftover.exists()


def test_a_pull_from_a_missing_remote_creates_nothing(two_versions, tmp_path):
    configs, _, roots = two_versions
    fresh = tmp_path / "fresh"
    with pytest.raises(SyncError):
        pull(configs[0], fresh, REPO_ID, roots[0].name, str(tmp_path / "no_such_remote"))
    assert not fresh.exists()


def test_an_unreachable_hub_is_one_line(two_versions, tmp_path, user_env):
    configs, _, roots = two_versions
    env = {**user_env, "HF_ENDPOINT": f"http://127.0.0.1:{free_port()}"}
    done = wtl_cli(
        "pull", REPO_ID, "--revision", roots[0].name, config=configs[0], out=tmp_path, env=env
    )
    assert done.returncode == 2 and "cannot reach the hub" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr
    # a user who set HF_HUB_OFFLINE is told that is why
    done = wtl_cli(
        "pull",
        REPO_ID,
        "--revision",
        roots[0].name,
        config=configs[0],
        out=tmp_path,
        env={**env, "HF_HUB_OFFLINE": "1"},
    )
    assert done.returncode == 2 and "HF_HUB_OFFLINE is set" in done.stderr, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_a_second_run_of_a_version_is_the_same_content(two_versions, tmp_path):
    """stats.json keys sorted, times kept out of the lineage: another process's run of the
    same version (other hash seed) writes identical files, so pushing it is a no-op."""
    from pipeline.lineage import content_manifest

    configs, out, roots = two_versions
    script = (
        "import sys\nfrom pipeline.config import load_config\nfrom pipeline.runner import run\n"
        f"run(load_config({str(configs[0].path)!r}, 'smoke'), sys.argv[1], ['reacher_demos'],"
        " quiet=True, log=lambda *_: None)\n"
    )
    again = tmp_path / "again"
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    subprocess.run([sys.executable, "-c", script, str(again)], env=env, check=True, cwd=ROOT)
    other = again / "reacher_demos" / roots[0].name
    assert content_manifest(other) == content_manifest(roots[0])
    remote = git_remote(tmp_path / "remote")
    push(configs[0], out, "reacher_demos", REPO_ID, str(remote))
    assert "nothing sent" in push(configs[0], again, "reacher_demos", REPO_ID, str(remote))


def test_wtl_eval_takes_a_hub_model_id(olah, tmp_path, user_env):
    """`wtl eval --policy.path=org/name` downloads the checkpoint through the hub API (olah
    over a git repo), with the environment a user has."""
    from policies.factory import make_policy

    mirrors, endpoint = olah
    repo = git_remote(mirrors / "models" / "wtl" / "reacher-mil")
    make_policy("wtl_mil", 12, 2).save_pretrained(repo)
    subprocess.run(["git", "-C", str(repo), "add", "."], check=True)
    subprocess.run(
        ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c"],
        check=True,
    )
    env = {**user_env, "HF_ENDPOINT": endpoint, "HF_HOME": str(tmp_path / "hf")}
    out = tmp_path / "eval"
    argv = ["--policy.path=wtl/reacher-mil", "--env.type=reacher", "--eval.n_episodes=2"]
    done = subprocess.run(
        [BIN / "wtl", "eval", *argv, f"--output_dir={out}"],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads((out / "eval_info.json").read_text())["overall"]["n_episodes"] == 2
    missing = subprocess.run(
        [BIN / "wtl", "eval", "--policy.path=wtl/no-such-model", "--env.type=reacher"],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert missing.returncode == 2 and "wtl/no-such-model" in missing.stderr
    assert len(missing.stderr.strip().splitlines()) == 1, missing.stderr
