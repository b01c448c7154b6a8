"""The Hugging Face Hub as a dataset store, through huggingface_hub (what LeRobot's own push
uses). HF_TOKEN and HF_ENDPOINT come from the environment as usual; the token is never
printed or written anywhere by us."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.remotes import CODEBASE_TAG, RemoteFile, SyncError, checked_path

REPO_TYPE = "dataset"


class HubRemote:
    def __init__(self, repo_id: str):
        from huggingface_hub import HfApi

        self.repo_id = repo_id
        self.api = HfApi()

    def __str__(self) -> str:
        return f"{self.api.endpoint}/datasets/{self.repo_id}"

    @contextmanager
    def _reachable(self) -> Iterator[None]:
        """A hub that cannot be reached (no network, offline mode, a dead endpoint) is one
        line naming it, not a traceback."""
        import httpx
        from huggingface_hub.errors import OfflineModeIsEnabled

        try:
            yield
        except OfflineModeIsEnabled:
            raise SyncError(
                f"{self}: HF_HUB_OFFLINE is set in the environment; unset it to push or pull"
            ) from None
        except (httpx.TransportError, ConnectionError, TimeoutError) as err:
            raise SyncError(f"{self}: cannot reach the hub: {str(err).splitlines()[0]}") from None

    def _tags(self) -> set[str]:
        from huggingface_hub.errors import HfHubHTTPError

        try:
            with self._reachable():
                refs = self.api.list_repo_refs(self.repo_id, repo_type=REPO_TYPE)
        except HfHubHTTPError as err:
            if err.response is not None and err.response.status_code == 404:
                return set()  # no such repository (yet)
            raise SyncError(f"{self}: {str(err).splitlines()[0]}") from None
        return {t.name for t in refs.tags}

    def published(self, tag: str) -> dict[str, RemoteFile] | None:
        if tag not in self._tags():
            return None
        files = {}
        with self._reachable():
            entries = list(
                self.api.list_repo_tree(
                    self.repo_id, recursive=True, expand=True, revision=tag, repo_type=REPO_TYPE
                )
            )
        for entry in entries:
            if not hasattr(entry, "size") or entry.path == ".gitattributes":
                continue  # folders
            checked_path(entry.path, str(self))
            lfs = getattr(entry, "lfs", None)
            if lfs:
                sha256 = lfs["sha256"] if isinstance(lfs, dict) else lfs.sha256
                files[entry.path] = RemoteFile(int(entry.size), sha256, None)
            else:
                files[entry.path] = RemoteFile(int(entry.size), None, entry.blob_id)
        return files

    def publish(self, root: Path, tag: str, message: str) -> None:
        from huggingface_hub.errors import HfHubHTTPError

        try:
            with self._reachable():
                self._publish(root, tag, message)
        except HfHubHTTPError as err:  # the server's own words, without our headers or token
            raise SyncError(
                f"{self}: the hub refused the push: {str(err).splitlines()[0]}"
            ) from None

    def _publish(self, root: Path, tag: str, message: str) -> None:
        from huggingface_hub.errors import HfHubHTTPError

        self.api.create_repo(self.repo_id, repo_type=REPO_TYPE, exist_ok=True)
        commit = self.api.upload_folder(
            repo_id=self.repo_id, folder_path=root, repo_type=REPO_TYPE, commit_message=message
        )
        self.api.create_tag(self.repo_id, tag=tag, revision=commit.oid, repo_type=REPO_TYPE)
        try:  # LeRobot's codebase tag follows the newest push (as its push_to_hub does)
            self.api.delete_tag(self.repo_id, tag=CODEBASE_TAG, repo_type=REPO_TYPE)
        except HfHubHTTPError:
            pass
        self.api.create_tag(
            self.repo_id, tag=CODEBASE_TAG, revision=commit.oid, repo_type=REPO_TYPE
        )

    def download(self, tag: str, dest: Path) -> dict[str, RemoteFile]:
        from huggingface_hub import snapshot_download

        files = self.published(tag)  # every path checked before anything is written
        if files is None:
            raise SyncError(f"{self}: no tag {tag!r}")
        with self._reachable():
            snapshot_download(
                self.repo_id,
                repo_type=REPO_TYPE,
                revision=tag,
                local_dir=dest,
                allow_patterns=sorted(files),
            )
        shutil.rmtree(dest / ".cache", ignore_errors=True)  # huggingface_hub's bookkeeping
        (dest / ".gitattributes").unlink(missing_ok=True)  # the repo's, not the dataset's
        return files
