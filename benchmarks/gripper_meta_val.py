"""Evaluate the gripper pipeline on the meta-validation tasks (never meta-test), as declared
or with some stage params changed: how this project chooses the gripper's settings.

Each variant is a name and its overrides (``stage.key=value``, nested keys with dots, values
read as YAML). For each variant this declares, next to stages.yaml's stages, renamed copies
(``<stage>__<variant>``) of the stages it overrides and of everything downstream of them on
the way to ``gripper_eval``, plus a copy of ``gripper_eval`` with ``split: meta_val``. They
run with the normal runner in the same output dir, so whatever a variant does not change is
reused, and every variant's checkpoints and rollouts are versioned datasets like the main
pipeline's. A variant with no overrides costs one meta_val evaluation.

Run:  uv run python benchmarks/gripper_meta_val.py base \\
          one_trial:gripper_trials.trials_per_task=1 \\
          demo_steps:gripper_wtl.policy_config.trial_conv_demo=steps
"""

from __future__ import annotations

import argparse
import copy
import json
import tempfile
from pathlib import Path

import yaml

from pipeline.config import load_config
from pipeline.results import RESULTS_FILE
from pipeline.runner import run

EVAL_STAGE = "gripper_eval"


def parse_variant(text: str) -> tuple[str, dict[str, dict]]:
    """``name:stage.key=value,stage.a.b=value`` -> (name, {stage: {key: value, a: {b: ...}}})."""
    name, _, assignments = text.partition(":")
    overrides: dict[str, dict] = {}
    for assignment in filter(None, assignments.split(",")):
        path, sep, value = assignment.partition("=")
        stage, *keys = path.split(".")
        if not sep or not keys:
            raise SystemExit(f"variant {name!r}: {assignment!r} is not stage.key=value")
        node = overrides.setdefault(stage, {})
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = yaml.safe_load(value)
    return name, overrides


def _merge(params: dict, overrides: dict) -> dict:
    out = copy.deepcopy(params)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def variant_spec(spec: dict, variants: list[tuple[str, dict[str, dict]]]) -> tuple[dict, list[str]]:
    """stages.yaml's content with each variant's copied stages and meta_val evaluate stage
    added; returns it and the evaluate stages' names (in the variants' order)."""
    spec = copy.deepcopy(spec)
    stages, presets = spec["stages"], spec.get("presets") or {}
    evals = []
    for name, overrides in variants:
        unknown = sorted(set(overrides) - set(stages))
        if unknown:
            raise SystemExit(f"variant {name!r}: no stage named {', '.join(unknown)}")
        suffix = "__" + name
        renamed: dict[str, str] = {}
        for stage_name in _closure(stages, EVAL_STAGE):  # in dependency order
            deps = (stages[stage_name].get("deps") or {}).values()
            if stage_name in overrides or stage_name == EVAL_STAGE or renamed.keys() & set(deps):
                renamed[stage_name] = stage_name + suffix
        for stage_name, new in renamed.items():
            stage = copy.deepcopy(stages[stage_name])
            stage["deps"] = {r: renamed.get(d, d) for r, d in (stage.get("deps") or {}).items()}
            stage["params"] = _merge(stage.get("params") or {}, overrides.get(stage_name, {}))
            if stage_name == EVAL_STAGE:
                stage["params"].update(split="meta_val", summary_recording=False)
            stages[new] = stage
            for preset in presets.values():
                if preset and stage_name in preset:
                    preset[new] = copy.deepcopy(preset[stage_name])
        evals.append(renamed[EVAL_STAGE])
    return spec, evals


def _closure(stages: dict, target: str) -> list[str]:
    """``target`` and everything it depends on, in stages.yaml's (dependency) order."""
    needed, todo = set(), [target]
    while todo:
        name = todo.pop()
        if name not in needed:
            needed.add(name)
            todo += list((stages[name].get("deps") or {}).values())
    return [name for name in stages if name in needed]


def run_variants(
    variants: list[tuple[str, dict[str, dict]]],
    config: str = "stages.yaml",
    preset: str = "default",
    out: str = "outputs",
) -> dict[str, dict]:
    """Run every variant's meta_val evaluation; returns {variant: its results file}."""
    spec, evals = variant_spec(yaml.safe_load(Path(config).read_text()), variants)
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", dir=".", delete=False) as f:
        yaml.safe_dump(spec, f, sort_keys=False)
        path = Path(f.name)
    try:
        paths = run(load_config(path, preset), Path(out), targets=evals)
    finally:
        path.unlink()
    return {
        name: json.loads((paths[stage] / "meta" / RESULTS_FILE).read_text())
        for (name, _), stage in zip(variants, evals, strict=True)
    }


def print_table(results: dict[str, dict], preset: str) -> None:
    table = {}
    for name, result in results.items():
        suite = next(k for k in result if k not in ("curves", "outcome_matrices"))
        table[name] = {m: r["mean"] for m, r in result[suite].items()}
    methods = [m for m in next(iter(table.values())) if m != "expert"]
    print(f"meta_val success ({preset} preset)")
    print(f"{'variant':<20}" + "".join(f"{m:>12}" for m in methods))
    for name, row in table.items():
        print(f"{name:<20}" + "".join(f"{row[m]:>12.3f}" for m in methods))
    best = {m: max(table, key=lambda s, m=m: table[s][m]) for m in methods}
    print("best per method: " + ", ".join(f"{m} {s}" for m, s in best.items()))
    print(json.dumps({"meta_val_success": table, "best": best}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("variants", nargs="+", help="name[:stage.key=value,...]")
    parser.add_argument("--preset", default="default")
    parser.add_argument("--out", default="outputs")
    parser.add_argument("-c", "--config", default="stages.yaml")
    args = parser.parse_args()
    variants = [parse_variant(v) for v in args.variants]
    print_table(run_variants(variants, args.config, args.preset, args.out), args.preset)


if __name__ == "__main__":
    main()
