"""A git remote with git-lfs as a dataset store (a self-hosted server, a shared filesystem,
or the hub itself over git). Tags are git tags; large files go through LFS and are checked
against their pointers' sha256 on the way back."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from pipeline.dataset_files import LFS_PATTERNS, is_lfs
from pipeline.remotes import CODEBASE_TAG, RemoteFile, SyncError, checked_path, redact

POINTER = re.compile(
    r"version https://git-lfs\.github\.com/spec/v1\noid sha256:([0-9a-f]{64})\nsize (\d+)\n"
)
IDENTITY = ("-c", "user.name=wtl", "-c", "user.email=wtl@localhost")
CLONE_PREFIX = "wtl-git-"
BLOB_MODES = ("100644", "100755")  # regular files; a symlink (120000) or submodule is refused


class GitLfsRemote:
    def __init__(self, url: str):
        self.url = url if "://" in url or url.startswith("git@") else Path(url).resolve().as_uri()

    def __str__(self) -> str:
        return redact(self.url)

    # -- git plumbing ------------------------------------------------------------------------
    def _git(self, cwd: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        env = {**os.environ, "GIT_LFS_SKIP_SMUDGE": "1", "GIT_TERMINAL_PROMPT": "0"}
        # the remote's URL (and so any token in it) is given per command, never written into
        # the temporary clone's .git/config; git passes it on to git-lfs
        remote = ("-c", f"remote.origin.url={self.url}")
        done = subprocess.run(
            ["git", *IDENTITY, *remote, *args], cwd=cwd, env=env, capture_output=True, text=True
        )
        if check and done.returncode != 0:
            message = redact(done.stderr.strip() or done.stdout.strip())
            raise SyncError(f"git {args[0]} with {self}: {message}")
        return done

    def _workdir(self) -> Path:
        """A temporary clone, removed by the caller on every exit path; clones that a killed
        process left behind are removed here."""
        remove_leftover_clones()
        work = Path(tempfile.mkdtemp(prefix=f"{CLONE_PREFIX}{os.getpid()}-"))
        try:
            self._git(work, "init", "-q", "-b", "main")
            self._git(work, "lfs", "install", "--local")
        except BaseException:
            shutil.rmtree(work, ignore_errors=True)
            raise
        return work

    def _remote_refs(self, work: Path) -> dict[str, str]:
        done = self._git(work, "ls-remote", "origin")
        refs = {}
        for line in done.stdout.splitlines():
            sha, ref = line.split("\t")
            refs[ref] = sha
        return refs

    def _tree(self, work: Path, rev: str) -> dict[str, RemoteFile]:
        listing = self._git(work, "ls-tree", "-r", "-l", "-z", rev).stdout
        files = {}
        for entry in filter(None, listing.split("\0")):
            meta, path = entry.split("\t", 1)
            mode, kind, sha, size = meta.split()
            checked_path(path, f"{self} {rev}")
            if kind != "blob" or mode not in BLOB_MODES:
                raise SyncError(f"{self} {rev}: {path!r} is a {kind} of mode {mode}, not a file")
            if path == ".gitattributes":
                continue
            pointer = (
                POINTER.fullmatch(self._git(work, "cat-file", "-p", sha).stdout)
                if int(size) < 200
                else None
            )
            if pointer:
                files[path] = RemoteFile(int(pointer.group(2)), pointer.group(1), None)
            else:
                files[path] = RemoteFile(int(size), None, sha)
        return files

    def _fetch_tag(self, work: Path, tag: str) -> bool:
        refs = self._remote_refs(work)
        if f"refs/tags/{tag}" not in refs:
            return False
        self._git(work, "fetch", "-q", "--depth", "1", "origin", f"refs/tags/{tag}:refs/tags/{tag}")
        return True

    # -- the backend interface -----------------------------------------------------------------
    def published(self, tag: str) -> dict[str, RemoteFile] | None:
        work = self._workdir()
        try:
            return self._tree(work, tag) if self._fetch_tag(work, tag) else None
        finally:
            shutil.rmtree(work, ignore_errors=True)

    def publish(self, root: Path, tag: str, message: str) -> None:
        work = self._workdir()
        try:
            refs = self._remote_refs(work)
            if "refs/heads/main" in refs:  # go on from the remote's history
                self._git(work, "fetch", "-q", "origin", "main")
                self._git(work, "reset", "-q", "--soft", "FETCH_HEAD")
            (work / ".gitattributes").write_text(
                "".join(f"{p} filter=lfs diff=lfs merge=lfs -text\n" for p in LFS_PATTERNS)
            )
            for path in Path(root).rglob("*"):
                if path.is_file():
                    target = work / path.relative_to(root)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(path, target)
            self._git(work, "add", "-A")  # the LFS clean filter makes the pointers
            self._git(work, "commit", "-q", "--allow-empty", "-m", message)
            self._git(work, "tag", tag)
            self._git(work, "tag", "-f", CODEBASE_TAG)
            self._git(work, "push", "-q", "origin", "HEAD:refs/heads/main", f"refs/tags/{tag}")
            self._git(work, "push", "-q", "-f", "origin", f"refs/tags/{CODEBASE_TAG}")
        finally:
            shutil.rmtree(work, ignore_errors=True)

    def download(self, tag: str, dest: Path) -> dict[str, RemoteFile]:
        """Fetch ``tag`` into ``dest`` (which must not exist); return the remote's checksums.

        Raises SyncError naming every file whose content is missing or does not match."""
        work = self._workdir()
        try:
            if not self._fetch_tag(work, tag):
                raise SyncError(f"{self}: no tag {tag!r}")
            files = self._tree(work, tag)
            # a failed object is reported below by file, with git-lfs's own message
            fetched = self._git(work, "lfs", "fetch", "origin", f"refs/tags/{tag}", check=False)
            problems = []
            dest.mkdir(parents=True)
            objects = work / ".git" / "lfs" / "objects"
            for path, remote in files.items():
                target = dest / checked_path(path, str(self))
                target.parent.mkdir(parents=True, exist_ok=True)
                if not target.resolve().is_relative_to(dest.resolve()):
                    raise SyncError(f"{self}: {path!r} would be written outside {dest}")
                if remote.sha256:
                    source = objects / remote.sha256[:2] / remote.sha256[2:4] / remote.sha256
                    if not source.is_file():
                        problems.append(f"{path}: LFS object {remote.sha256[:12]} not fetched")
                        continue
                    shutil.copyfile(source, target)
                else:
                    blob = subprocess.run(
                        ["git", "cat-file", "blob", remote.git_sha1], cwd=work, capture_output=True
                    )
                    target.write_bytes(blob.stdout)
                if is_lfs(path) and not remote.sha256:
                    problems.append(f"{path}: stored in git, not LFS (expected a pointer)")
            if problems:
                detail = redact(fetched.stderr.strip())
                raise SyncError("; ".join(problems) + (f" (git-lfs: {detail})" if detail else ""))
            return files
        finally:
            shutil.rmtree(work, ignore_errors=True)


def remove_leftover_clones() -> None:
    """Temporary clones (``wtl-git-<pid>-*``) of processes that are gone."""
    for clone in Path(tempfile.gettempdir()).glob(f"{CLONE_PREFIX}*"):
        pid = clone.name[len(CLONE_PREFIX) :].split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(clone, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
