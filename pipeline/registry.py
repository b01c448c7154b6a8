"""The stage registry: names in stages.yaml -> plain Python functions.

A stage is a function ``fn(params, ctx) -> None`` that writes its one output under
``ctx.output``. It is registered with the dataclass that types its params and the kind of
output it materialises. The runner looks stages up here and knows nothing else about them.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import importlib.util
import pkgutil
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cache
from typing import Literal

from pipeline.code_version import source_tree  # the parse the code versions share

OutputKind = Literal["dataset", "checkpoint", "results"]

# Packages whose modules define stages. Importing every module in them fills the registry;
# they are found on disk, not imported by name, so a new stage module changes no other
# stage's code version (pipeline.code_version follows import statements).
STAGE_PACKAGES = ("pipeline.stages",)


@dataclass(frozen=True)
class RegisteredStage:
    name: str
    fn: Callable[..., None]
    params_type: type
    output: OutputKind
    inputs: tuple[str, ...]  # the input roles stages.yaml must bind in ``deps``
    optional_inputs: tuple[str, ...] = ()  # roles it may bind (e.g. an extra method to evaluate)

    @property
    def module(self) -> str:
        return self.fn.__module__

    def param_fields(self) -> dict[str, dataclasses.Field]:
        return {f.name: f for f in dataclasses.fields(self.params_type)}


_REGISTRY: dict[str, RegisteredStage] = {}


def stage(
    name: str,
    *,
    params: type,
    output: OutputKind,
    inputs: tuple[str, ...] = (),
    optional_inputs: tuple[str, ...] = (),
) -> Callable:
    """Register ``fn`` as the stage function called ``name`` in stages.yaml."""
    if not dataclasses.is_dataclass(params):
        raise TypeError(f"stage {name!r}: params must be a dataclass, got {params!r}")

    def register(fn: Callable[..., None]) -> Callable[..., None]:
        if name in _REGISTRY and _REGISTRY[name].fn is not fn:
            raise ValueError(f"stage function {name!r} registered twice")
        _REGISTRY[name] = RegisteredStage(
            name, fn, params, output, tuple(inputs), tuple(optional_inputs)
        )
        return fn

    return register


def registered_stages() -> dict[str, RegisteredStage]:
    _import_stage_modules()
    return dict(_REGISTRY)


def stage_module_names() -> list[str]:
    """The modules that define stages, found on disk (none is imported)."""
    names = []
    for package_name in STAGE_PACKAGES:
        spec = importlib.util.find_spec(package_name)
        locations = spec.submodule_search_locations if spec else None
        names += [m.name for m in pkgutil.iter_modules(locations or [], f"{package_name}.")]
    return sorted(names)


@cache
def _import_stage_modules() -> None:
    """Once per process: a stage module added while a pipeline runs is not picked up."""
    for name in stage_module_names():
        importlib.import_module(name)


@cache
def _stage_index() -> dict[str, str]:
    """Stage function name -> the stage module that registers it, read from the modules'
    source (``@stage("name", ...)``) without importing any, once per process."""
    index = {}
    for module in stage_module_names():
        tree = source_tree(module)
        for node in ast.walk(tree) if tree is not None else ():
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "stage"
                and node.args
                and isinstance(node.args[0], ast.Constant)
            ):
                index[node.args[0].value] = module
    return index


def stages_named(names: Iterable[str]) -> dict[str, RegisteredStage]:
    """The registered stages among ``names``, importing only the stage modules that define
    them (a pipeline of a few stages, or of stages registered elsewhere, such as a test's,
    imports no other stage's torch and lerobot). Every stage module is imported where a name
    is not found that way, so a name missing from the result is registered nowhere."""
    wanted = {name for name in names if isinstance(name, str)}
    for name in wanted - set(_REGISTRY):
        if (module := _stage_index().get(name)) is not None:
            importlib.import_module(module)
    if not wanted <= set(_REGISTRY):
        _import_stage_modules()
    return {name: _REGISTRY[name] for name in wanted if name in _REGISTRY}


def get_stage(name: str) -> RegisteredStage:
    if name in _REGISTRY:  # its module is imported: the others need not be (a worker's)
        return _REGISTRY[name]
    stages = registered_stages()
    if name not in stages:
        raise KeyError(name)
    return stages[name]
