"""`wtl push` and `wtl pull`: a stage's dataset to and from a remote, by stage version.

Push sends only a complete dataset (finalized, every data and video file present, card and
lineage there), tags it with its stage version (and LeRobot's ``v3.0``), refuses to replace a
tag that holds other content and does nothing when the same content is already there.
Pull downloads a tag into a staging folder, checks every file against the remote's
checksums (LFS sha256, git blob ids for small files) and against the content manifest the
dataset's own lineage promises, refuses a tag whose manifest changed since an earlier pull
into the same ``--out`` (``.wtl-pulls.json``), validates the stage and version it would be
placed as, and only then renames it into ``<out>/<stage>/<version>/``, where ``wtl run`` takes
it as the stage's output. A remote is untrusted input: nothing it names is written outside
the pull's staging dir.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

from data_cards import rerender_card
from pipeline.dataset_files import incomplete, manifest
from pipeline.lineage import (
    CARD_FILE,
    VERSION,
    content_manifest,
    is_complete,
    pull_dir,
    push_dir,
    read_lineage,
    version_dir,
)
from pipeline.locks import locked
from pipeline.remotes import CODEBASE_TAG, RemoteFile, SyncError, make_remote

PULLS_FILE = ".wtl-pulls.json"  # in --out: the manifest digest each (remote, tag) held
VOLATILE = ("meta/wtl_run.json", "wtl_run.json")  # when a run was, not what it made
# not compared: when a run was, and the card (rendered for the repo a copy is in)
NOT_CONTENT = (*VOLATILE, CARD_FILE)


def differences(root: Path, remote: dict[str, RemoteFile]) -> list[str]:
    """Files of ``root`` that do not match the remote's checksums (and files only one has)."""
    local = {p: d for p, d in manifest(root).items() if p not in NOT_CONTENT}
    remote = {p: f for p, f in remote.items() if p not in NOT_CONTENT}
    problems = [f"{path}: missing" for path in sorted(set(remote) - set(local))]
    problems += [f"{path}: not on the remote" for path in sorted(set(local) - set(remote))]
    for path in sorted(set(local) & set(remote)):
        mine, theirs = local[path], remote[path]
        if mine.size != theirs.size:
            problems.append(f"{path}: {mine.size} bytes, the remote says {theirs.size}")
        elif theirs.sha256 and mine.sha256 != theirs.sha256:
            problems.append(
                f"{path}: sha256 {mine.sha256[:12]}, the remote says {theirs.sha256[:12]}"
            )
        elif theirs.git_sha1 and mine.git_sha1 != theirs.git_sha1:
            problems.append(
                f"{path}: git blob {mine.git_sha1[:12]}, the remote says {theirs.git_sha1[:12]}"
            )
    return problems


def push(config, out: Path, stage: str, repo_id: str, remote: str | None = None) -> str:
    from pipeline.runner import output_path

    if stage not in config.stages:
        raise SyncError(f"wtl push: no stage {stage!r} in {config.path}")
    if config.stages[stage].output != "dataset":
        raise SyncError(f"wtl push: {stage} outputs a {config.stages[stage].output}, not a dataset")
    root = output_path(config, out, stage)
    problems = incomplete(root)
    if problems:
        raise SyncError(f"{root} is not a complete dataset, nothing sent: " + "; ".join(problems))
    version = root.name
    backend = make_remote(repo_id, remote)
    published = backend.published(version)
    if published is not None:
        changed = differences(root, published)
        if not changed:
            return f"{stage} {version}: already on {backend} with the same content; nothing sent"
        raise SyncError(
            f"{backend}: tag {version} already holds different content ({'; '.join(changed[:5])}); "
            "refusing to overwrite a published version"
        )
    staging, lock = push_dir(Path(out))
    with locked(lock):
        shutil.rmtree(staging, ignore_errors=True)
        try:
            copy = _linked_copy(root, staging / version)
            rerender_card(root, repo_id, copy / CARD_FILE)  # the card names the repo it is in
            backend.publish(copy, version, f"{stage} {version} (wtl push)")
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    return f"{stage} {version}: pushed to {backend} as tag {version} (and {CODEBASE_TAG})"


def _linked_copy(root: Path, dest: Path) -> Path:
    """``root`` as hard links (no bytes copied) but the card, which is re-rendered."""
    for path in sorted(root.rglob("*")):
        if path.is_file() and path.relative_to(root).as_posix() != CARD_FILE:
            target = dest / path.relative_to(root)
            target.parent.mkdir(parents=True, exist_ok=True)
            try:
                os.link(path, target)
            except OSError:  # another filesystem, or links not allowed
                shutil.copy2(path, target)
    return dest


def pull(
    config, out: Path, repo_id: str, revision: str, remote: str | None = None
) -> tuple[Path, str]:
    """Download, verify, place. Returns the placed path and a one-line report."""
    backend = make_remote(repo_id, remote)
    out = Path(out)
    if backend.published(revision) is None:  # before anything is created
        raise SyncError(f"{backend}: no tag {revision!r}")
    out.mkdir(parents=True, exist_ok=True)
    staging, lock = pull_dir(out)
    with locked(lock):
        shutil.rmtree(staging, ignore_errors=True)
        try:
            final, stage, version, state = _pull_into(config, out, backend, revision, staging)
        finally:
            shutil.rmtree(staging, ignore_errors=True)
    if state == "identical":
        return final, f"{stage} {version}: already in {final}, identical"
    report = f"{stage} {version}: pulled from {backend} {revision}, verified, in {final}"
    from pipeline.runner import stage_versions

    current = stage_versions(config)[stage]["version"]
    state = "up to date" if current == version else f"not the current version ({current})"
    return final, report + f"; for preset {config.preset} it is {state}"


def _pull_into(config, out: Path, backend, revision: str, staging: Path):
    files = backend.download(revision, staging / "dataset")
    dataset = staging / "dataset"
    problems = differences(dataset, files)
    if problems:
        raise SyncError(
            f"{backend} {revision}: download does not match the remote: " + "; ".join(problems)
        )
    lineage = read_lineage(dataset)
    if lineage is None:
        raise SyncError(f"{backend} {revision}: no meta/wtl_lineage.json; not a wtl stage dataset")
    stage, version = _destination(config, backend, revision, lineage)
    promised = lineage.get("manifest")
    if not isinstance(promised, dict):
        raise SyncError(f"{backend} {revision}: its lineage has no content manifest to check")
    swapped = _manifest_differences(content_manifest(dataset), promised)
    if swapped:
        raise SyncError(
            f"{backend} {revision}: content does not match the manifest its lineage promises: "
            + "; ".join(swapped[:5])
        )
    with locked(out / ".lock-pulls"):
        _check_pull_record(out, backend, revision, promised)
    final = version_dir(out, stage, version)
    if final.exists():
        if is_complete(final) and not differences(final, files):
            return final, stage, version, "identical"
        raise SyncError(f"{final} exists and differs from {backend} {revision}; not replaced")
    final.parent.mkdir(parents=True, exist_ok=True)
    dataset.rename(final)
    with locked(out / ".lock-pulls"):
        _record_pull(out, backend, revision, promised)
    return final, stage, version, "placed"


def _destination(config, backend, revision: str, lineage: dict) -> tuple[str, str]:
    """The stage and version a pulled dataset is placed as, from its lineage: a declared
    stage, a version of the runner's pattern, the version the tag names."""
    stage, version = lineage.get("stage"), lineage.get("version")
    if not isinstance(stage, str) or stage not in config.stages:
        raise SyncError(
            f"{backend} {revision}: its lineage names stage {stage!r}, not a stage of {config.path}"
        )
    if not isinstance(version, str) or not VERSION.fullmatch(version):
        raise SyncError(f"{backend} {revision}: its lineage names version {version!r}")
    if revision not in (version, CODEBASE_TAG):
        raise SyncError(f"{backend}: tag {revision!r} holds {stage} version {version}")
    return stage, version


def _manifest_differences(actual: dict[str, str], promised: dict[str, str]) -> list[str]:
    actual = {p: d for p, d in actual.items() if p not in NOT_CONTENT}
    problems = [f"{p}: missing" for p in sorted(set(promised) - set(actual))]
    problems += [f"{p}: not in the manifest" for p in sorted(set(actual) - set(promised))]
    problems += [
        f"{p}: sha256 {actual[p][:12]}, the manifest says {promised[p][:12]}"
        for p in sorted(set(actual) & set(promised))
        if actual[p] != promised[p]
    ]
    return problems


def _digest(promised: dict[str, str]) -> str:
    return hashlib.sha256(json.dumps(promised, sort_keys=True).encode()).hexdigest()


def _records(out: Path) -> dict[str, str]:
    path = out / PULLS_FILE
    return json.loads(path.read_text()) if path.is_file() else {}


def _check_pull_record(out: Path, backend, revision: str, promised: dict[str, str]) -> None:
    """A tag that held other content at an earlier pull into ``out`` has moved: refused."""
    if revision == CODEBASE_TAG:  # LeRobot's tag follows the newest push by design
        return
    known = _records(out).get(f"{backend} {revision}")
    if known is not None and known != _digest(promised):
        raise SyncError(
            f"{backend}: tag {revision!r} held other content when it was pulled before "
            "(the tag moved); refusing it"
        )


def _record_pull(out: Path, backend, revision: str, promised: dict[str, str]) -> None:
    records = {**_records(out), f"{backend} {revision}": _digest(promised)}
    path = out / PULLS_FILE
    partial = path.with_name(f"{path.name}.partial")
    partial.write_text(json.dumps(records, indent=1, sort_keys=True) + "\n")
    partial.replace(path)
