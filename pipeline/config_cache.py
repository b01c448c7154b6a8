"""A cache of validated pipelines, so that `wtl status` imports nothing heavy.

Validating stages.yaml builds every stage's params dataclass, and a training stage's
``policy_config`` its policy's LeRobot config class: that imports every stage module, torch
and lerobot (~10-30 s). The result depends only on what the key below hashes: the file's
text, the preset, the code version of every stage module (its import closure, read from the
source without importing it), the config loader's own modules and lerobot's version. So a
validation done once (by any `wtl` command) is reused until one of those changes; commands
that run stages never use the cache.

Entries are small JSON files in ``$WTL_CACHE_DIR``, else ``$XDG_CACHE_HOME/wtl``, else
``~/.cache/wtl``. An unreadable or unwritable cache is no cache: the pipeline is validated.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from pipeline.code_version import code_version
from pipeline.registry import stage_module_names

FORMAT = 1  # bump when what an entry holds changes
# the loader's own code: not in any stage's closure, but it decides what validation accepts
LOADER_MODULES = ("config.py", "registry.py", "typecheck.py", "config_cache.py")


def cache_dir() -> Path:
    if os.environ.get("WTL_CACHE_DIR"):
        return Path(os.environ["WTL_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "wtl"


def _lerobot_version() -> str:
    try:
        return version("lerobot")
    except PackageNotFoundError:
        return "none"


def key(text: str, preset: str) -> str:
    digest = hashlib.sha256(f"{FORMAT}\0{preset}\0{_lerobot_version()}\0{text}".encode())
    for module in stage_module_names():
        digest.update(f"\0{module}={code_version(module)}".encode())
    here = Path(__file__).parent
    for name in LOADER_MODULES:
        digest.update((here / name).read_bytes())
    return digest.hexdigest()[:24]


def read(entry_key: str) -> dict[str, Any] | None:
    try:
        return json.loads((cache_dir() / f"config-{entry_key}.json").read_text())
    except (OSError, ValueError):
        return None


def write(entry_key: str, entry: dict[str, Any]) -> None:
    """Atomically (a reader sees a whole entry or none); silently nothing if unwritable."""
    folder = cache_dir()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=folder, suffix=".tmp", delete=False) as f:
            json.dump(entry, f, sort_keys=True, default=str)
        os.replace(f.name, folder / f"config-{entry_key}.json")
    except OSError:
        pass
