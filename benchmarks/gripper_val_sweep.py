"""Choose the gripper policies' hyperparameters on the meta-validation tasks (never meta-test).

The paper (appendix C.2) sweeps K in {10, 20} MDN components and learning rates in
[1e-3, 1e-2] per method and keeps the best by meta_val success. This declares that sweep as
stages: per setting, copies of the gripper pipeline's training stages (BC, MIL, pi_I, trials,
pi_II) with the setting applied, and an evaluate stage on ``split: meta_val``. They run with
the normal runner in the same output dir, so the demonstrations are shared and every
variant's checkpoints and rollouts are versioned datasets like the main pipeline's.

Run:  uv run python benchmarks/gripper_val_sweep.py --components 10 20 --lrs 1e-3 3e-3
      (the pipeline's own setting costs one meta_val evaluation; every other setting about
      one gripper pipeline, ~45 min at the default preset on 2 cores)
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

TRAIN_STAGES = (
    "gripper_bc",
    "gripper_mil",
    "gripper_wtl_trial",
    "gripper_trials",
    "gripper_wtl",
)
EVAL_STAGE = "gripper_eval"


def variant_name(components: int, lr: float) -> str:
    return f"k{components}_lr{lr:g}"


def sweep_spec(spec: dict, settings: list[tuple[int, float]]) -> tuple[dict, list[str]]:
    """stages.yaml's content with, per setting, renamed copies of the gripper stages and a
    meta_val evaluate stage; returns it and the evaluate stages' names."""
    spec = copy.deepcopy(spec)
    stages, presets = spec["stages"], spec.get("presets", {})
    evals = []
    for components, lr in settings:
        suffix = "__" + variant_name(components, lr)
        # the pipeline's own setting reuses its stages: only the meta_val evaluation is new
        own = all(_setting_of(stages[name]) in (None, (components, lr)) for name in TRAIN_STAGES)
        copied = (EVAL_STAGE,) if own else (*TRAIN_STAGES, EVAL_STAGE)
        renamed = {name: name + suffix for name in copied}
        for name, new in renamed.items():
            stage = copy.deepcopy(stages[name])
            stage["deps"] = {role: renamed.get(dep, dep) for role, dep in stage["deps"].items()}
            params = stage.setdefault("params", {})
            if stage["fn"] in ("train_policy", "train_retrial"):
                params["lr"] = lr
                params["policy_config"] = {
                    **params.get("policy_config", {}),
                    "mdn_components": components,
                }
            if name == EVAL_STAGE:
                params.update(split="meta_val", summary_recording=False)
            stages[new] = stage
            for overrides in presets.values():
                if overrides and name in overrides:
                    overrides[new] = copy.deepcopy(overrides[name])
        evals.append(renamed[EVAL_STAGE])
    return spec, evals


def _setting_of(stage: dict) -> tuple[int, float] | None:
    """(K, lr) of a training stage as declared (None for stages that do not train)."""
    if stage["fn"] not in ("train_policy", "train_retrial"):
        return None
    params = stage.get("params", {})
    components = params.get("policy_config", {}).get("mdn_components", 10)
    return components, params.get("lr", 1e-3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--components", type=int, nargs="+", default=[10, 20])
    parser.add_argument("--lrs", type=float, nargs="+", default=[1e-3, 3e-3])
    parser.add_argument("--preset", default="default")
    parser.add_argument("--out", default="outputs")
    parser.add_argument("-c", "--config", default="stages.yaml")
    args = parser.parse_args()
    settings = [(k, lr) for k in args.components for lr in args.lrs]
    spec, evals = sweep_spec(yaml.safe_load(Path(args.config).read_text()), settings)
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", dir=".", delete=False) as f:
        yaml.safe_dump(spec, f, sort_keys=False)
        path = Path(f.name)
    try:
        config = load_config(path, args.preset)
        paths = run(config, Path(args.out), targets=evals)
    finally:
        path.unlink()
    table = {}
    for (k, lr), name in zip(settings, evals, strict=True):
        results = json.loads((paths[name] / "meta" / RESULTS_FILE).read_text())
        suite = next(iter(results))
        table[variant_name(k, lr)] = {m: r["mean"] for m, r in results[suite].items()}
    methods = [m for m in next(iter(table.values())) if m != "expert"]
    print(f"meta_val success ({args.preset} preset)")
    print("setting          " + "".join(f"{m:>12}" for m in methods))
    for setting, row in table.items():
        print(f"{setting:<17}" + "".join(f"{row[m]:>12.3f}" for m in methods))
    best = {m: max(table, key=lambda s, m=m: table[s][m]) for m in methods}
    print("best per method: " + ", ".join(f"{m} {s}" for m, s in best.items()))
    print(json.dumps({"meta_val_success": table, "best": best}))


if __name__ == "__main__":
    main()
