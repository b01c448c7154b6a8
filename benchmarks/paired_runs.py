"""Paired differences between runs, method by method: each later rollouts dataset minus the
first, on the tasks and training seeds both scored. Two runs of the same preset at two
settings (or two commits) meet exactly there, so what changed between them gets an interval
of its own instead of two overlapping ones.

    uv run python benchmarks/paired_runs.py OUT_A/gripper_rollouts/<version> \\
        OUT_B/gripper_rollouts/<version> [--json]

A method is paired only where both datasets have the same (task, seed) grid; a method one
run lacks, or scored on other tasks or seeds, is listed as not paired. The bootstrap is
``benchmarks/meta_val.py``'s (stream ``bootstrap`` 0), so on meta_val rollouts the figures
are the ones a variant run would print.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from meta_val import paired_to_first, rollouts_grids


def paired_runs(roots: list[Path]) -> dict[str, dict]:
    """{later root: {"paired": {method: difference to the first root}, "not_paired": [...]}}."""
    if len(roots) < 2:
        raise SystemExit("paired_runs: give at least two rollouts datasets")
    runs = {str(root): {"rollouts": root} for root in roots}
    grids = rollouts_grids(runs)  # each dataset read once
    paired = paired_to_first(runs, grids=grids)
    methods = {name: set(g.methods) - {"expert"} for name, g in grids.items()}
    first, *others = runs
    return {
        name: {
            "paired": paired.get(name, {}),
            "not_paired": sorted((methods[name] | methods[first]) - set(paired.get(name, {}))),
        }
        for name in others
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rollouts", type=Path, nargs="+", help="meta_test_rollouts output dirs")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args()
    result = paired_runs(args.rollouts)
    if args.json:
        print(json.dumps(result, indent=2))
        return
    for name, row in result.items():
        print(f"{name} - {args.rollouts[0]}")
        for method, diff in row["paired"].items():
            low, high = diff["ci95"]
            claim = "excludes 0" if diff["excludes_zero"] else "includes 0"
            print(f"  {method:<12} {diff['mean']:+.3f}  [{low:+.3f}, {high:+.3f}]  {claim}")
        if row["not_paired"]:
            print(f"  not paired (one run lacks it, or other tasks or seeds): {row['not_paired']}")


if __name__ == "__main__":
    main()
