"""The paper's one run of Algorithm 2 per task and seed, from a rollouts dataset that ran
several (``repeats``): its repeat 0 alone, scored with the scoring stage's own code and
bootstrap stream, so it can be set beside a 1-run result.

    uv run python benchmarks/first_run.py OUT/gripper_rollouts/<version> [--seed 1]

``--seed`` is the scoring stage's ``seed`` (0 in the default preset, 1 under ``reseed``);
with it the printed figures are the ones ``wtl results`` gave for a 1-run dataset of the
same episodes.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pipeline.scoring import Grids, score_table
from pipeline.seeds import stream_rng
from pipeline.statistics import REPLICATES
from pipeline.viz import DatasetView


def first_run(root: Path, seed: int = 0, replicates: int = REPLICATES) -> dict:
    """{"methods": the results table's rows, "differences": its paired differences} of
    repeat 0 (``Grids(runs=1)``), drawn from the bootstrap stream in the scoring stage's
    order (``score_table``)."""
    view = DatasetView.open(root)
    grids = Grids(view.bank, view.suite, runs=1)
    rng = stream_rng("bootstrap", seed)
    table, paired = score_table(grids, view.suite.group_name, replicates, rng)
    return {"methods": table, "differences": paired}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rollouts", type=Path, help="a meta_test_rollouts output dir")
    parser.add_argument("--seed", type=int, default=0, help="the scoring stage's seed")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args()
    result = first_run(args.rollouts, args.seed)
    if args.json:
        print(json.dumps(result, indent=2))
        return
    for name, row in result["methods"].items():
        low, high = row["ci95"]
        print(f"{name:<12} {row['mean']:.3f}  [{low:.3f}, {high:.3f}]")
    for name, diff in result["differences"].items():
        low, high = diff["ci95"]
        claim = "excludes 0" if diff["excludes_zero"] else "includes 0"
        print(f"{name:<12} {diff['mean']:+.3f}  [{low:+.3f}, {high:+.3f}]  {claim}")


if __name__ == "__main__":
    main()
