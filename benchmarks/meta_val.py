"""Evaluate variants of a pipeline on the meta-validation tasks (never meta-test): how this
project chooses its settings, the same way for every method.

A variant is a name, optionally ``@`` the methods to evaluate (``+``-separated), and its
overrides (``stage.key=value``, nested keys with dots, values read as YAML). For each variant
this declares, next to stages.yaml's stages, a copy of the target's rollouts stage with
``split: meta_val`` (or ``--split``'s) that binds only the variant's methods (all of them by
default), a copy of the scoring stage, and renamed copies (``<stage>__<variant>``) of the
overridden stages and of everything between them and those rollouts. They run with the
normal runner in the same output dir, so whatever a variant does not change is reused, and
every variant's checkpoints and rollouts are versioned datasets like the main pipeline's.
``stage.deps.role=upstream`` rebinds an input instead (``null`` unbinds it):
``gripper_wtl.deps.init=gripper_mil`` starts pi_II from MIL's weights.

``--split meta_train`` scores the variants on the tasks their policies trained on instead
(the same protocol; how well the policies fit them, against meta_val: a generalisation gap, or
none). Meta-test is never a choice.

``--sweep STAGE ...`` is the paper's Table 2 sweep (appendix C.2): per training stage, every
(MDN components K, learning rate) of ``--components`` x ``--lrs`` (only the lrs where the
stage's head has no K), each evaluated on that stage's own method; the same grid, steps and
seeds for every method.

Run:  uv run python benchmarks/meta_val.py --target gripper_eval base \\
          one_trial:gripper_trials.trials_per_task=1
      uv run python benchmarks/meta_val.py --target gripper_eval \\
          --sweep gripper_bc gripper_mil gripper_wtl_trial --components 10 20 \\
          --lrs 1e-3 3.16e-3 1e-2 --json docs/meta_val_gripper.json
"""

from __future__ import annotations

import argparse
import copy
import json
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from pipeline.config import load_config
from pipeline.methods import method
from pipeline.results import RESULTS_FILE, SECTIONS
from pipeline.runner import run
from pipeline.scoring import Grids
from pipeline.seeds import stream_rng
from pipeline.statistics import REPLICATES, paired_difference
from pipeline.viz import DatasetView
from pipeline.workers import unwind_on_sigterm, usable_cpus

# the tasks a variant is scored on: meta_val chooses settings; meta_train tells how well the
# policies fit the tasks they trained on (a generalisation gap, or none); meta-test never
SPLITS = ("meta_val", "meta_train")


@dataclass
class Variant:
    name: str
    overrides: dict[str, dict] = field(default_factory=dict)  # stage -> params (nested)
    methods: tuple[str, ...] | None = None  # rollouts inputs to bind (None: all declared)


def _split_top_level(text: str) -> list[str]:
    """Split at the commas outside brackets, so a YAML list stays one value
    (``a.hidden_dims=[100, 100],b.lr=0.01``)."""
    parts, depth, start = [], 0, 0
    for i, char in enumerate(text):
        depth += {"[": 1, "{": 1, "]": -1, "}": -1}.get(char, 0)
        if char == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    return [*parts, text[start:]]


def parse_variant(text: str) -> Variant:
    """``name[@method+method]:stage.key=value,stage.a.b=value`` -> Variant(name, {stage:
    {key: value, ...}}, methods): ``@`` names the only methods to evaluate."""
    head, _, assignments = text.partition(":")
    name, _, methods = head.partition("@")
    overrides: dict[str, dict] = {}
    for assignment in filter(None, _split_top_level(assignments)):
        path, sep, value = assignment.partition("=")
        stage, *keys = path.split(".")
        if not sep or not keys:
            raise SystemExit(f"variant {name!r}: {assignment!r} is not stage.key=value")
        node = overrides.setdefault(stage, {})
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = yaml.safe_load(value)
    return Variant(name, overrides, tuple(methods.split("+")) if methods else None)


def _merge(params: dict, overrides: dict) -> dict:
    out = copy.deepcopy(params)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def variant_spec(
    spec: dict,
    target: str,
    variants: list[Variant],
    preset: str = "default",
    split: str = "meta_val",
) -> tuple[dict, list[str]]:
    """stages.yaml's content with each variant's stages added; returns it and the variants'
    scoring stages (in order). ``target`` is a scoring stage (its input: the rollouts).
    What a variant copies follows the graph as ``preset`` wires it (a preset may rebind a
    stage's inputs: vision_cpu trains on the keypoint demos). ``split``: the tasks the
    variants' rollouts run on (``SPLITS``; never meta-test)."""
    if split not in SPLITS:
        raise SystemExit(f"--split: {split!r} is not one of {', '.join(SPLITS)} (never meta_test)")
    spec = copy.deepcopy(spec)
    stages, presets = spec["stages"], spec.get("presets") or {}
    if target not in stages:
        raise SystemExit(f"--target: no stage named {target!r}")
    wiring = presets.get(preset) or {}

    def preset_deps_of(name: str) -> dict[str, str | None]:
        return {**(stages[name].get("deps") or {}), **((wiring.get(name) or {}).get("deps") or {})}

    rollouts = stages[target]["deps"]["rollouts"]
    scores = []
    for variant in variants:
        unknown = sorted(set(variant.overrides) - set(stages))
        if unknown:
            raise SystemExit(f"variant {variant.name!r}: no stage named {', '.join(unknown)}")
        suffix = "__" + variant.name
        # ``stage.deps.role=upstream`` rebinds an input; every other override is a param
        overrides = {
            n: {k: v for k, v in o.items() if k != "deps"} for n, o in variant.overrides.items()
        }
        rebound = {n: o["deps"] for n, o in variant.overrides.items() if "deps" in o}
        for name, roles in rebound.items():
            if not isinstance(roles, dict):
                raise SystemExit(f"variant {variant.name!r}: {name}.deps: expected role=stage")
            missing = sorted({u for u in roles.values() if u is not None} - set(stages))
            if missing:
                raise SystemExit(f"variant {variant.name!r}: {name}.deps: no stage named {missing}")

        def deps_of(name: str, rebound=rebound) -> dict[str, str]:  # the variant's wiring
            deps = {**preset_deps_of(name), **rebound.get(name, {})}
            return {role: up for role, up in deps.items() if up is not None}

        deps = deps_of(rollouts)
        if variant.methods is not None:
            wanted = set(variant.methods) | {method(m).needs for m in variant.methods} - {None}
            deps = {role: up for role, up in deps.items() if role == "demos" or role in wanted}
        renamed: dict[str, str] = {}
        for name in _closure(stages, deps_of, list(deps.values())):  # in dependency order
            upstream = deps_of(name).values()
            if name in overrides or name in rebound or renamed.keys() & set(upstream):
                renamed[name] = name + suffix
        copies = {rollouts: (rollouts + suffix, deps), target: (target + suffix, None)}
        copies.update({name: (new, None) for name, new in renamed.items()})
        for name, (new, bound) in copies.items():
            stage = copy.deepcopy(stages[name])
            stage_deps = bound if bound is not None else deps_of(name)
            stage["deps"] = {r: renamed.get(d, d) for r, d in stage_deps.items()}
            if name == target:
                stage["deps"] = {"rollouts": rollouts + suffix}
            stage["params"] = _merge(stage.get("params") or {}, overrides.get(name, {}))
            if name == rollouts:
                stage["params"]["split"] = split
            if name == target:
                stage["params"]["summary_recording"] = False
            stages[new] = stage
            for entries in presets.values():  # every preset's settings, for the copy too
                if entries and name in entries:
                    entry = copy.deepcopy(entries[name])
                    if "deps" in entry:  # the preset's wiring, onto the variant's copies
                        entry["deps"] = {
                            r: renamed.get(u, u)
                            for r, u in {**entry["deps"], **rebound.get(name, {})}.items()
                            if name != rollouts or r in deps  # keep the variant's binding
                        }
                    # a preset's params override the stage's: the variant's must win over both
                    entries[new] = _merge(entry, overrides.get(name, {}))
        scores.append(target + suffix)
    return spec, scores


def _closure(stages: dict, deps_of, targets: list[str]) -> list[str]:
    """``targets`` and everything they depend on (``deps_of``), each after its inputs (a
    preset's wiring need not follow stages.yaml's order: the keypoint stages come last)."""
    order: list[str] = []

    def visit(name: str) -> None:
        if name not in order:
            for upstream in deps_of(name).values():
                visit(upstream)
            order.append(name)

    for name in sorted(targets, key=list(stages).index):
        visit(name)
    return order


def sweep_variants(
    spec: dict, stages: list[str], components: list[int], lrs: list[float]
) -> list[Variant]:
    """Per training stage and (K, lr): the stage at that setting, evaluated on its method.
    The stage's declared setting reuses the pipeline's own checkpoints."""
    variants = []
    for name in stages:
        params = spec["stages"][name].get("params") or {}
        config = params.get("policy_config") or {}
        ks = components if config.get("head") == "mdn" else [None]
        for k in ks:
            for lr in lrs:
                overrides: dict = {}
                if lr != params.get("lr", 1e-3):
                    overrides["lr"] = lr
                if k is not None and k != config.get("mdn_components", 10):
                    overrides["policy_config"] = {"mdn_components": k}
                label = f"{name}_lr{lr:g}" + (f"_k{k}" if k is not None else "")
                variants.append(
                    Variant(label, {name: overrides} if overrides else {}, (params["policy"],))
                )
    return variants


def run_variants(
    variants: list[Variant],
    target: str,
    config: str = "stages.yaml",
    preset: str = "default",
    out: str = "outputs",
    jobs: int = 1,
    split: str = "meta_val",
) -> dict[str, dict]:
    """Run every variant's scoring on ``split`` (``jobs`` stages side by side, one torch
    thread each, as ``wtl run``); returns {variant: its results file}."""
    text = Path(config).read_text()
    spec, scores = variant_spec(yaml.safe_load(text), target, variants, preset, split)
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", dir=".", delete=False) as f:
        yaml.safe_dump(spec, f, sort_keys=False)
        path = Path(f.name)
    try:
        paths = run(load_config(path, preset), Path(out), targets=scores, jobs=jobs)
    finally:
        path.unlink()
    rollouts = spec["stages"][target]["deps"]["rollouts"]
    return {
        v.name: {
            "results": json.loads((paths[stage] / "meta" / RESULTS_FILE).read_text()),
            "rollouts": paths[f"{rollouts}__{v.name}"],
        }
        for v, stage in zip(variants, scores, strict=True)
    }


def rollouts_grids(runs: dict[str, dict]) -> dict[str, Grids]:
    """{variant: the (task, seed) grids of its rollouts dataset}."""
    views = {name: DatasetView.open(r["rollouts"]) for name, r in runs.items()}
    return {name: Grids(view.bank, view.suite) for name, view in views.items()}


def paired_to_first(
    runs: dict[str, dict],
    replicates: int = REPLICATES,
    grids: dict[str, Grids] | None = None,
) -> dict[str, dict]:
    """{variant: {method: paired difference to the first variant}} for every later variant
    and method both evaluated: the same meta_val tasks and training seeds, so a setting is
    chosen on an interval of its own effect, not on two overlapping ones. ``grids``:
    ``rollouts_grids(runs)``, when the caller has them already."""
    first, *others = runs
    grids = grids or rollouts_grids(runs)
    rng = stream_rng("bootstrap", 0)
    out: dict[str, dict] = {}
    for name in others:
        for m in sorted(set(grids[name].methods) & set(grids[first].methods) - {"expert"}):
            (a, tasks_a, seeds_a), (b, tasks_b, seeds_b) = grids[name].grid(m), grids[first].grid(m)
            if (tasks_a, seeds_a) == (tasks_b, seeds_b):
                out.setdefault(name, {})[m] = paired_difference(a, b, replicates, rng)
    return out


def table(runs: dict[str, dict]) -> dict[str, dict[str, dict]]:
    """{variant: {method: {mean, ci95}}} of the variants' results (on ``--split``'s tasks)."""
    out = {}
    for name, variant_run in runs.items():
        result = variant_run["results"]
        suite = next(k for k in result if k not in SECTIONS)
        out[name] = {
            m: {"mean": r["mean"], "ci95": r["ci95"]}
            for m, r in result[suite].items()
            if m != "expert"
        }
    return out


def print_table(rows: dict[str, dict[str, dict]], preset: str, split: str = "meta_val") -> None:
    methods = sorted({m for row in rows.values() for m in row})
    print(f"{split} ({preset} preset): mean per method")
    print(f"{'variant':<36}" + "".join(f"{m:>12}" for m in methods))
    for name, row in rows.items():
        print(
            f"{name:<36}"
            + "".join(f"{row[m]['mean']:>12.3f}" if m in row else f"{'':>12}" for m in methods)
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("variants", nargs="*", help="name[:stage.key=value,...]")
    parser.add_argument("--target", default="gripper_eval", help="the scoring stage")
    parser.add_argument("--sweep", nargs="*", default=[], help="training stages to sweep")
    parser.add_argument("--components", type=int, nargs="+", default=[10, 20])
    parser.add_argument("--lrs", type=float, nargs="+", default=[1e-3, 3.16e-3, 1e-2])
    parser.add_argument("--preset", default="default")
    parser.add_argument(
        "--split", choices=SPLITS, default="meta_val", help="the tasks scored (meta_val)"
    )
    parser.add_argument("--out", default="outputs")
    parser.add_argument("-j", "--jobs", type=int, default=usable_cpus(), help="stages at once")
    parser.add_argument("--json", type=Path, help="also write the table here")
    parser.add_argument("-c", "--config", default="stages.yaml")
    args = parser.parse_args()
    unwind_on_sigterm()  # a TERM unwinds, as in `wtl run`: the temporary stages file goes too
    spec = yaml.safe_load(Path(args.config).read_text())
    variants = [parse_variant(v) for v in args.variants]
    variants += sweep_variants(spec, args.sweep, args.components, args.lrs)
    if not variants:
        raise SystemExit("give variants or --sweep STAGE ...")
    runs = run_variants(
        variants, args.target, args.config, args.preset, args.out, args.jobs, args.split
    )
    rows, paired = table(runs), paired_to_first(runs)
    print_table(rows, args.preset, args.split)
    first = next(iter(runs))
    for name, methods in paired.items():
        for m, d in methods.items():
            lo, hi = d["ci95"]
            print(f"{name} - {first} ({m}): {d['mean']:+.3f} [{lo:+.3f}, {hi:+.3f}]")
    if args.json:
        body = {"preset": args.preset, args.split: rows, f"paired_to_{first}": paired}
        args.json.write_text(json.dumps(body, indent=1))


if __name__ == "__main__":
    main()
