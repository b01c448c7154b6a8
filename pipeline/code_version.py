"""A stage's code version: a hash of the source it runs.

We hash the module that defines the stage function and, transitively, every module of this
project it imports (found by reading import statements, not by running anything), plus the
data files those modules declare they read: a module-level ``DATA_FILES = ("assets/x.xml",)``
(paths relative to the module's folder, literal strings, so they are read without importing
the module) registers them. The runner's own modules are left out: changing how stages are
scheduled does not change what they produce.

What a stage's inputs were computed with is not repeated here: it is in their versions. The
suite a generic stage runs on enters that way, through the demos stage that imports it.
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
        "pipeline.config_cache",
        "pipeline.workers",
        "pipeline.ray_executor",
    }
)
DATA_FILES = "DATA_FILES"  # the module-level name that registers a module's data files


PROJECT_ROOT = Path(__file__).resolve().parent.parent  # where the project packages live


@cache
def _module_file(name: str) -> Path | None:
    """A project module's source file, found on disk as the import system would find it (a
    module file, or a package's ``__init__.py``), without importing anything: finding
    ``env.gripper.env`` by ``importlib`` would run ``env/__init__`` (and import gymnasium),
    which `wtl status` cannot afford."""
    if name.split(".")[0] not in PROJECT_PACKAGES:  # a stage module of a plugin, say
        return _found_by_import_system(name)
    base = PROJECT_ROOT.joinpath(*name.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _found_by_import_system(name: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
        return None
    return Path(spec.origin)


def _tree(path: Path) -> ast.Module:
    stat = path.stat()
    return _parse(path, stat.st_mtime_ns, stat.st_size)


def source_tree(name: str) -> ast.Module | None:
    """Module ``name``'s parsed source, found and parsed without importing it (the parse
    the code versions use, so reading a module for another purpose parses it once)."""
    path = _module_file(name)
    return _tree(path) if path is not None else None


@cache
def _parse(path: Path, _mtime: int, _size: int) -> ast.Module:
    """Parsed once per file version (an edited file is parsed again)."""
    return ast.parse(path.read_text(), filename=str(path))


def data_files(path: Path) -> list[Path]:
    """The files a module registers in its ``DATA_FILES`` (a literal tuple of paths relative
    to its folder)."""
    for node in _tree(path).body:
        if isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id == DATA_FILES for t in targets):
                names = ast.literal_eval(node.value)
                return [path.parent / name for name in names]
    return []


def _imports(name: str, path: Path) -> frozenset[str]:
    stat = path.stat()
    return _imports_of(name, path, stat.st_mtime_ns, stat.st_size)


@cache
def _imports_of(name: str, path: Path, _mtime: int, _size: int) -> frozenset[str]:
    """The project modules a file imports, read once per file version."""
    tree = _parse(path, _mtime, _size)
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
    return frozenset(m for m in found if m.split(".")[0] in PROJECT_PACKAGES)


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


def code_files(module: str) -> list[tuple[str, Path]]:
    """What a stage module's code version covers, as (name, file): its import closure's
    sources (named by module) and the data files they register (``module:relative path``)."""
    files = []
    for name, path in module_closure(module):
        files.append((name, path))
        files += [(f"{name}:{d.relative_to(path.parent)}", d) for d in data_files(path)]
    return files


def code_version(module: str) -> str:
    digest = hashlib.sha256()
    for name, path in code_files(module):
        if not path.is_file():
            raise FileNotFoundError(
                f"{path}: registered in {name.split(':')[0]}'s DATA_FILES but missing"
            )
        digest.update(name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]
