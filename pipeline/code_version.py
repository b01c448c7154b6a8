"""A stage's code version: a hash of the source it runs.

We hash the module that defines the stage function and, transitively, every module of this
project it imports (found by reading import statements, not by running anything), plus the
data files (card templates, MJCF assets) that sit beside those modules. The runner's own
modules are left out: changing how stages are scheduled does not change what they produce.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
from functools import cache
from pathlib import Path

PROJECT_PACKAGES = ("pipeline", "policies", "env", "data_cards")
RUNNER_MODULES = frozenset(
    {
        "pipeline",
        "pipeline.registry",
        "pipeline.config",
        "pipeline.runner",
        "pipeline.cli",
        "pipeline.code_version",
        "pipeline.lineage",
    }
)
DATA_SUFFIXES = (".md", ".xml", ".yaml", ".json")


@cache
def _module_file(name: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
        return None
    return Path(spec.origin)


def _imports(name: str, path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(p for p in [*parts, base] if p)
            found.add(base)
            # `from pkg import sub` may name a submodule
            found.update(f"{base}.{alias.name}" for alias in node.names)
    return {m for m in found if m.split(".")[0] in PROJECT_PACKAGES}


def module_closure(root: str) -> list[tuple[str, Path]]:
    """``root`` and the project modules it imports, transitively, as (name, file)."""
    seen: dict[str, Path] = {}
    stack = [root]
    while stack:
        name = stack.pop()
        if name in seen or (name in RUNNER_MODULES and name != root):
            continue
        path = _module_file(name)
        if path is None:
            continue
        seen[name] = path
        stack.extend(_imports(name, path))
        # importing a.b.c runs a/__init__ and a/b/__init__ too
        parts = name.split(".")
        stack.extend(".".join(parts[:i]) for i in range(1, len(parts)))
    return sorted(seen.items())


def code_version(module: str) -> str:
    digest = hashlib.sha256()
    data_dirs: set[Path] = set()
    for name, path in module_closure(module):
        digest.update(name.encode())
        digest.update(path.read_bytes())
        data_dirs.add(path.parent)
    for directory in sorted(data_dirs):
        for data_file in sorted(directory.iterdir()):
            if data_file.suffix in DATA_SUFFIXES and data_file.is_file():
                digest.update(data_file.name.encode())
                digest.update(data_file.read_bytes())
    return digest.hexdigest()[:12]
