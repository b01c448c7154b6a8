"""Load and validate stages.yaml: the pipeline as data.

    stages:
      <stage name>:
        fn: <registered stage function>
        deps: {<input role>: <stage name>, ...}     # optional
        params: {<param>: <value>, ...}             # optional, defaults from the function
    presets:
      <preset name>: {<stage name>: {<param>: <value>}}
      # a preset may also rebind a stage's inputs, or unbind an optional one with null:
      #   {<stage name>: {deps: {<input role>: <stage name> | null}}}
    default_targets: [<stage name>, ...]            # optional: what a bare `wtl run` runs
                                                    # (with their upstream); default all

The base params are the ``default`` preset. Every error names the file and the key path, and
nothing is run or written unless the whole file is valid: every preset's params are built into
their stage's params dataclass at load, so a params class's own checks (``__post_init__``
raising ``FieldError``, e.g. a training stage's ``policy_config``) run before anything does.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pipeline import config_cache
from pipeline.registry import RegisteredStage, registered_stages, stages_named
from pipeline.typecheck import FieldError, matches, type_name

DEFAULT_PRESET = "default"
_STAGE_KEYS = {"fn", "deps", "params", "description", "expected_s"}


class ConfigError(ValueError):
    """stages.yaml is invalid; the message names the file and key."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML where a key given twice in one mapping is an error, not last-wins (merge keys,
    ``<<: *anchor``, still override what they merge)."""

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"key {key!r} given twice (first on line {seen[key] + 1})",
                    key_node.start_mark,
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


@dataclass(frozen=True)
class StageSpec:
    name: str
    fn: str
    deps: dict[str, str]  # input role -> upstream stage name
    params: dict[str, Any]  # resolved: function defaults < stages.yaml < preset
    output: str
    module: str  # the module defining the stage function: what its code version hashes
    description: str = ""
    # about how long the stage takes, only to order a run that has no durations of its own
    # yet (a fresh --out); in no version
    expected_s: float | None = None


@dataclass(frozen=True)
class PipelineConfig:
    path: Path
    preset: str
    stages: dict[str, StageSpec]  # in dependency order
    presets: tuple[str, ...]
    default_targets: tuple[str, ...] = ()  # what a bare `wtl run` runs; () = every stage

    def upstream_closure(self, names: list[str]) -> list[str]:
        """``names`` and everything they depend on, in dependency order."""
        wanted: set[str] = set()
        stack = list(names)
        while stack:
            name = stack.pop()
            if name not in wanted:
                wanted.add(name)
                stack.extend(self.stages[name].deps.values())
        return [name for name in self.stages if name in wanted]


def load_config(
    path: str | Path, preset: str = DEFAULT_PRESET, cached: bool = False
) -> PipelineConfig:
    """The validated pipeline of ``path`` with ``preset`` applied.

    ``cached``: reuse the result of an earlier validation of the same file, preset and code
    (see ``pipeline.config_cache``) instead of importing every stage module, torch and
    lerobot to validate again: what lets `wtl status` answer in well under a second. Only
    commands that read the pipeline's versions and run no stage (status, stages, gc, push,
    pull) ask for it; `wtl run` validates.
    """
    path = Path(path)
    where = str(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(
            f"{where}: file not found (looked for {path.absolute()}; run wtl from the project"
            " root or pass -c/--config)"
        ) from None
    key = config_cache.key(text, preset)
    if cached and (entry := config_cache.read(key)) is not None:
        return _from_entry(entry, path)
    config = _validate(text, path, preset)
    config_cache.write(key, _to_entry(config))
    return config


def _to_entry(config: PipelineConfig) -> dict[str, Any]:
    return {
        "preset": config.preset,
        "presets": list(config.presets),
        "default_targets": list(config.default_targets),
        "stages": [dataclasses.asdict(spec) for spec in config.stages.values()],
    }


def _from_entry(entry: dict[str, Any], path: Path) -> PipelineConfig:
    """A cached validation. Params went through JSON (a tuple is a list now): their
    fingerprint, and so every version, is the same; stages are never run from it."""
    stages = {spec["name"]: StageSpec(**spec) for spec in entry["stages"]}
    return PipelineConfig(
        path, entry["preset"], stages, tuple(entry["presets"]), tuple(entry["default_targets"])
    )


def _validate(text: str, path: Path, preset: str) -> PipelineConfig:
    where = str(path)
    try:
        raw = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (a safe loader)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        at = f" line {mark.line + 1}, column {mark.column + 1}:" if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{where}:{at} not valid YAML: {problem}") from None
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: expected a mapping with 'stages' (and 'presets')")
    unknown = set(raw) - {"stages", "presets", "default_targets"}
    if unknown:
        raise ConfigError(f"{where}: unknown top-level key(s) {sorted(unknown)}")
    raw_stages = raw.get("stages")
    if not isinstance(raw_stages, dict) or not raw_stages:
        raise ConfigError(f"{where}: 'stages' must be a non-empty mapping")
    raw_presets = raw.get("presets") or {}
    if not isinstance(raw_presets, dict):
        raise ConfigError(f"{where}: 'presets' must be a mapping of preset name -> overrides")

    registry = stages_named(b.get("fn") for b in raw_stages.values() if isinstance(b, dict))
    declared: dict[str, tuple[RegisteredStage, dict[str, str], dict[str, Any], tuple]] = {}
    for name, body in raw_stages.items():
        key = f"{where}: stages.{name}"
        if not isinstance(body, dict):
            raise ConfigError(f"{key}: expected a mapping with 'fn'")
        extra = set(body) - _STAGE_KEYS
        if extra:
            raise ConfigError(
                f"{key}: unknown key(s) {sorted(extra)}; allowed {sorted(_STAGE_KEYS)}"
            )
        fn = body.get("fn")
        if fn not in registry:
            raise ConfigError(
                f"{key}.fn: unknown stage function {fn!r}; registered: "
                f"{sorted(registered_stages())}"
            )
        registered = registry[fn]
        deps = body.get("deps") or {}
        if not isinstance(deps, dict):
            raise ConfigError(f"{key}.deps: expected a mapping of input role -> stage name")
        required, optional = set(registered.inputs), set(registered.optional_inputs)
        if not required <= set(deps) <= required | optional:
            also = f" (and optionally {sorted(optional)})" if optional else ""
            raise ConfigError(
                f"{key}.deps: stage function {fn!r} takes inputs {sorted(required)}{also}, "
                f"got {sorted(deps)}"
            )
        for role, upstream in deps.items():
            if upstream not in raw_stages:
                raise ConfigError(f"{key}.deps.{role}: no stage named {upstream!r}")
        params = body.get("params") or {}
        if not isinstance(params, dict):
            raise ConfigError(f"{key}.params: expected a mapping")
        _check_params(registered, params, f"{key}.params")
        expected = body.get("expected_s")
        if expected is not None and (
            isinstance(expected, bool) or not isinstance(expected, int | float) or expected < 0
        ):
            raise ConfigError(f"{key}.expected_s: expected seconds >= 0, got {expected!r}")
        declared[name] = (
            registered,
            dict(deps),
            dict(params),
            (str(body.get("description", "")), None if expected is None else float(expected)),
        )

    presets = {DEFAULT_PRESET: {}, **raw_presets}
    for preset_name, overrides in presets.items():
        key = f"{where}: presets.{preset_name}"
        if overrides is None:
            continue
        if not isinstance(overrides, dict):
            raise ConfigError(f"{key}: expected a mapping of stage name -> params")
        for stage_name, values in overrides.items():
            if stage_name not in declared:
                raise ConfigError(f"{key}.{stage_name}: no stage named {stage_name!r}")
            if not isinstance(values, dict):
                raise ConfigError(f"{key}.{stage_name}: expected a mapping of params")
            params, deps = _split_deps(values)
            _check_params(declared[stage_name][0], params, f"{key}.{stage_name}")
            _preset_deps(declared[stage_name], deps, raw_stages, key, stage_name)
    if preset not in presets:
        raise ConfigError(f"{where}: unknown preset {preset!r}; declared: {sorted(presets)}")
    # every preset's stages are built (and their params checked), the chosen one kept
    chosen = {}
    for preset_name, overrides in presets.items():
        resolved = _resolve(declared, overrides or {}, where, preset_name)
        if preset_name == preset:
            chosen = resolved
    order = _topological_order({name: spec.deps for name, spec in chosen.items()}, where)
    stages = {name: chosen[name] for name in order}
    targets = _default_targets(raw, stages, where)
    return PipelineConfig(path, preset, stages, tuple(presets), targets)


def _resolve(declared: dict, overrides: dict, where: str, preset: str) -> dict[str, StageSpec]:
    """The declared stages with one preset applied (its params over theirs, its deps
    rebound), each stage's params built into its dataclass so that its checks run."""
    out = {}
    for name, (registered, deps, params, (description, expected_s)) in declared.items():
        location = f"stages.{name}.params"
        if name in overrides:
            preset_params, rebound = _split_deps(overrides[name])
            deps = {role: up for role, up in {**deps, **rebound}.items() if up is not None}
            params = {**params, **preset_params}
            location = f"presets.{preset}.{name}"
        resolved = {**_defaults(registered), **params}
        missing = [p for p, v in resolved.items() if v is dataclasses.MISSING]
        if missing:
            raise ConfigError(f"{where}: {location}: missing required {missing}")
        try:
            registered.params_type(**resolved)
        except FieldError as err:
            raise ConfigError(f"{where}: {location}.{err.key}: {err.message}") from None
        except (TypeError, ValueError) as err:
            raise ConfigError(f"{where}: {location}: {err}") from None
        out[name] = StageSpec(
            name,
            registered.name,
            deps,
            resolved,
            registered.output,
            registered.module,
            description,
            expected_s,
        )
    return out


def _default_targets(raw: dict, stages: dict, where: str) -> tuple[str, ...]:
    targets = raw.get("default_targets") or []
    if not isinstance(targets, list) or not all(isinstance(t, str) for t in targets):
        raise ConfigError(f"{where}: default_targets: expected a list of stage names")
    unknown = [t for t in targets if t not in stages]
    if unknown:
        raise ConfigError(f"{where}: default_targets: no stage named {', '.join(unknown)}")
    return tuple(targets)


def _split_deps(values: dict) -> tuple[dict, Any]:
    """A preset's entry for one stage as (params, deps rebinding)."""
    return {k: v for k, v in values.items() if k != "deps"}, values.get("deps") or {}


def _preset_deps(declared: tuple, deps: Any, raw_stages: dict, key: str, name: str) -> None:
    """A preset's ``deps``: each role rebound to a declared stage, or an optional one to null."""
    key = f"{key}.{name}.deps"
    if not isinstance(deps, dict):
        raise ConfigError(f"{key}: expected a mapping of input role -> stage name or null")
    registered = declared[0]
    for role, upstream in deps.items():
        if role not in (*registered.inputs, *registered.optional_inputs):
            raise ConfigError(f"{key}.{role}: {registered.name!r} has no input {role!r}")
        if upstream is None and role in registered.inputs:
            raise ConfigError(f"{key}.{role}: a required input cannot be unbound")
        if upstream is not None and upstream not in raw_stages:
            raise ConfigError(f"{key}.{role}: no stage named {upstream!r}")


def _defaults(registered: RegisteredStage) -> dict[str, Any]:
    out = {}
    for name, field in registered.param_fields().items():
        if field.default is not dataclasses.MISSING:
            out[name] = field.default
        elif field.default_factory is not dataclasses.MISSING:
            out[name] = field.default_factory()
        else:
            out[name] = dataclasses.MISSING
    return out


def _check_params(registered: RegisteredStage, values: dict[str, Any], key: str) -> None:
    hints = typing.get_type_hints(registered.params_type, include_extras=True)
    fields = registered.param_fields()
    for param, value in values.items():
        if param not in fields:
            raise ConfigError(
                f"{key}.{param}: unknown param of stage function {registered.name!r}; "
                f"known: {sorted(fields)}"
            )
        expected = hints[param]
        if not matches(value, expected):
            raise ConfigError(
                f"{key}.{param}: expected {type_name(expected)}, got {value!r} "
                f"({type(value).__name__})"
            )


def _topological_order(deps: dict[str, dict[str, str]], where: str) -> list[str]:
    order: list[str] = []
    state: dict[str, str] = {}

    def visit(name: str, path: list[str]) -> None:
        if state.get(name) == "done":
            return
        if state.get(name) == "visiting":
            cycle = path[path.index(name) :] + [name]
            raise ConfigError(f"{where}: stages: dependency cycle {' -> '.join(cycle)}")
        state[name] = "visiting"
        for upstream in deps[name].values():
            visit(upstream, path + [name])
        state[name] = "done"
        order.append(name)

    for name in deps:
        visit(name, [])
    return order
