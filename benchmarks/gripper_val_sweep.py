"""Choose the gripper policies' hyperparameters on the meta-validation tasks (never meta-test).

The paper (appendix C.2) sweeps K in {10, 20} MDN components and learning rates in
[1e-3, 1e-2] per method and keeps the best by meta_val success. This is that sweep as
variants of ``gripper_meta_val.py``: per setting, the training stages (BC, MIL, pi_I,
pi_II) with the setting applied, and what depends on them (trials), then an evaluate stage
on ``split: meta_val``; the demonstrations and any stage a setting leaves unchanged are
shared with the main pipeline's outputs.

Run:  uv run python benchmarks/gripper_val_sweep.py --components 10 20 --lrs 1e-3 3e-3
      (stages already at a setting are reused; a setting that changes every training
      stage costs about one gripper pipeline, ~50 min at the default preset on 2 cores)
"""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml
from gripper_meta_val import print_table, run_variants

TRAIN_STAGES = ("gripper_bc", "gripper_mil", "gripper_wtl_trial", "gripper_wtl")


def variant_name(components: int, lr: float) -> str:
    return f"k{components}_lr{lr:g}"


def sweep_variants(spec: dict, settings: list[tuple[int, float]]) -> list[tuple[str, dict]]:
    """Per (K, lr): the training stages whose declared setting differs, with it applied
    (the rest, and a setting the pipeline already has, reuse the pipeline's outputs)."""
    stages = spec["stages"]
    return [
        (
            variant_name(components, lr),
            {
                name: {"lr": lr, "policy_config": {"mdn_components": components}}
                for name in TRAIN_STAGES
                if _setting_of(stages[name]) != (components, lr)
            },
        )
        for components, lr in settings
    ]


def _setting_of(stage: dict) -> tuple[int, float]:
    """(K, lr) of a training stage as declared."""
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
    variants = sweep_variants(yaml.safe_load(Path(args.config).read_text()), settings)
    print_table(run_variants(variants, args.config, args.preset, args.out), args.preset)


if __name__ == "__main__":
    main()
