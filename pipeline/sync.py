"""`wtl push` and `wtl pull`: a stage's dataset to and from a remote, by stage version.

Push sends only a complete dataset (finalized, every data and video file present, card and
lineage there), tags it with its stage version (and LeRobot's ``v3.0``), refuses to replace a
tag that holds other content and does nothing when the same content is already there.
Pull downloads a tag into a staging folder, checks every file against the remote's
checksums (LFS sha256, git blob ids for small files), and only then renames it into
``<out>/<stage>/<version>/``, where ``wtl run`` takes it as the stage's output.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from pipeline.dataset_files import incomplete, manifest
from pipeline.lineage import is_complete, read_lineage, version_dir
from pipeline.remotes import CODEBASE_TAG, RemoteFile, SyncError, make_remote


def differences(root: Path, remote: dict[str, RemoteFile]) -> list[str]:
    """Files of ``root`` that do not match the remote's checksums (and files only one has)."""
    local = manifest(root)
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
    backend.publish(root, version, f"{stage} {version} (wtl push)")
    return f"{stage} {version}: pushed to {backend} as tag {version} (and {CODEBASE_TAG})"


def pull(
    config, out: Path, repo_id: str, revision: str, remote: str | None = None
) -> tuple[Path, str]:
    """Download, verify, place. Returns the placed path and a one-line report."""
    backend = make_remote(repo_id, remote)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    staging = out / f".tmp-pull-{os.getpid()}"
    shutil.rmtree(staging, ignore_errors=True)
    try:
        files = backend.download(revision, staging / "dataset")
        problems = differences(staging / "dataset", files)
        if problems:
            raise SyncError(
                f"{backend} {revision}: download does not match the remote: " + "; ".join(problems)
            )
        lineage = read_lineage(staging / "dataset")
        if lineage is None:
            raise SyncError(
                f"{backend} {revision}: no meta/wtl_lineage.json; not a wtl stage dataset"
            )
        stage, version = lineage["stage"], lineage["version"]
        if revision not in (version, CODEBASE_TAG) and len(revision) != 40:
            raise SyncError(f"{backend}: tag {revision!r} holds {stage} version {version}")
        final = version_dir(out, stage, version)
        if final.exists():
            if is_complete(final) and not differences(final, files):
                return final, f"{stage} {version}: already in {final}, identical"
            raise SyncError(f"{final} exists and differs from {backend} {revision}; not replaced")
        final.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging / "dataset", final)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    report = f"{stage} {version}: pulled from {backend} {revision}, verified, in {final}"
    if stage in config.stages:
        from pipeline.runner import stage_versions

        current = stage_versions(config)[stage]["version"]
        state = "up to date" if current == version else f"not the current version ({current})"
        report += f"; for preset {config.preset} it is {state}"
    return final, report
