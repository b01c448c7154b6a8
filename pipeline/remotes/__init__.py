"""Where stage datasets are published: the Hugging Face Hub, or any git remote with git-lfs.

Both backends offer the same three operations on a repository and a tag:
``published(tag)`` (the remote's checksums of that tag's files, or None), ``publish(root,
tag, message)`` (send a dataset, tag it with ``tag`` and LeRobot's ``v3.0``) and
``download(tag, dest)`` (fetch a tag's files and check every one against the remote's
checksums, raising ``SyncError`` naming each bad file).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import PurePosixPath

CODEBASE_TAG = "v3.0"  # the tag stock LeRobotDataset resolves


class SyncError(RuntimeError):
    """A push or pull that must not go on; the message names the files or refs at fault."""


@dataclass(frozen=True)
class RemoteFile:
    """A remote's checksum of one file: sha256 for LFS files, else the git blob id."""

    size: int
    sha256: str | None
    git_sha1: str | None


def redact(url: str) -> str:
    """A URL without credentials (user:token@, up to the last @ before the host, so a raw @
    inside a password does not leak what follows it; ?token=), fit for logs and messages."""
    url = re.sub(r"//[^/?#]*@", "//***@", url)
    return re.sub(r"([?&](?:token|access_token|password)=)[^&]+", r"\1***", url)


def checked_path(path: str, where: str) -> PurePosixPath:
    """A remote's file path, refused unless it is a plain relative path below the dataset:
    not absolute, no ``..``, ``.`` or empty parts, no backslash or NUL (a remote is untrusted
    input: its paths must not write outside the pull's staging dir)."""
    parts = path.split("/")
    bad = (
        not path
        or path.startswith("/")
        or "\\" in path
        or "\0" in path
        or any(part in ("", ".", "..") for part in parts)
    )
    if bad:
        raise SyncError(f"{where}: refusing the remote's path {path!r} (not a plain relative path)")
    return PurePosixPath(path)


def make_remote(repo_id: str, remote: str | None):
    """The git+LFS backend for ``remote`` (a git URL or path), else the Hugging Face Hub."""
    if "/" not in repo_id or repo_id.count("/") != 1:
        raise SyncError(f"--repo-id {repo_id!r}: expected ORG/NAME")
    if remote:
        from pipeline.remotes.git_lfs import GitLfsRemote

        return GitLfsRemote(remote)
    from pipeline.remotes.hub import HubRemote

    return HubRemote(repo_id)
