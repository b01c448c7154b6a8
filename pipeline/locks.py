"""OS file locks on files in the output dir (``flock``: per open file, so a lock this process
holds is seen by its own other opens too; over NFS Linux maps it to a POSIX lock, so runs on
hosts sharing ``--out`` see each other's). Lock files are never deleted: removing one while
another run opens it would let two runs hold "the" lock."""

from __future__ import annotations

import fcntl
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

_HELD: dict[Path, int] = {}  # locks this process holds: path -> fd


@contextmanager
def locked(path: Path, on_wait: Callable[[], None] | None = None) -> Iterator[None]:
    """Hold the lock on ``path`` (created if missing) for the block; if another run holds
    it, call ``on_wait`` once and wait."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if on_wait is not None:
                on_wait()
            fcntl.flock(fd, fcntl.LOCK_EX)
        _HELD[path.resolve()] = fd
        yield
    finally:
        _HELD.pop(path.resolve(), None)
        os.close(fd)  # releases the lock


def held_elsewhere(path: Path) -> bool:
    """Whether another process (or another lock of this one) holds the lock on ``path``."""
    path = Path(path)
    if path.resolve() in _HELD or not path.exists():
        return path.resolve() in _HELD
    fd = os.open(path, os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)
    return False
