"""Where the gripper's meta-test episodes stop, from their episode facts: per family and
method, how many episodes came within reach of the target, lifted it (grasp, pick and place),
put it down on an edge (pick and place) and did the task; WTL's re-trials also split by
the outcome of their own trial.

The outcome matrix says *that* a re-trial missed the object after a successful trial; this
says at which step of the task it stopped (never reached it, reached but did not lift it,
lifted but did not finish), which tells a policy that chose the wrong object from one that
chose right and could not do the task. A second table names the edges of the pick-and-place
episodes that put the right object down on another edge than the demo's (the demo's edge ->
the edges it touched), per method and for WTL's re-trials by their trial's outcome. Reads
only the rollouts dataset.

Run:  uv run python benchmarks/retrial_failures.py outputs/gripper_rollouts/<version>
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

from env.gripper.outcomes import (
    APPROACH_RADIUS,
    LIFT_HEIGHT,
    LIFTED,
    PLACE_LIFT_HEIGHT,
    PLACED,
    REACH_BUTTON,
    REACH_OBJECT,
)
from env.gripper.scene import EDGES
from pipeline.lerobot_io import episode_bounds, read_columns
from pipeline.viz import DatasetView, trial_pairs

LIFT = {"grasp": LIFT_HEIGHT, "pick_place": PLACE_LIFT_HEIGHT}  # the family's own lift check


def per_episode(root: Path, key: str, step: str) -> np.ndarray:
    """A per-frame column's value at each episode's ``first`` or ``last`` frame."""
    data = read_columns(root, ["episode_index", key])
    starts, lengths = episode_bounds(data["episode_index"])
    values = data[key].reshape(len(data["episode_index"]), -1)
    return values[starts if step == "first" else starts + lengths - 1]


def steps_reached(family: str, slot: int, facts: np.ndarray, success: bool) -> dict[str, bool]:
    reach = facts[REACH_BUTTON] if family == "button" else facts[REACH_OBJECT]
    steps = {"reached": bool(reach[slot] < APPROACH_RADIUS)}
    if family in LIFT:
        steps["lifted"] = bool(facts[LIFTED][slot] > LIFT[family])
    if family == "pick_place":  # put down on an edge after the lift: any edge, or the demo's
        steps["placed"] = bool(facts[PLACED].reshape(2, -1)[slot].any())
    steps["success"] = success
    return steps


Rows = dict[tuple[str, str], dict[str, int]]  # (family, row) -> counts


def table(view: DatasetView, slots: np.ndarray, facts: np.ndarray) -> Rows:
    """(family, row) -> counts of episodes and of each step reached; rows: each method's
    final-checkpoint episodes, and WTL's re-trials after each trial outcome."""
    rows: Rows = {}
    for e, names in row_names(view).items():
        family = view.task(e).facts["family"]
        steps = steps_reached(family, int(slots[e]), facts[e], bool(view.bank.success[e]))
        for name in names:
            counts = rows.setdefault((family, name), {"episodes": 0})
            counts["episodes"] += 1
            for step, done in steps.items():
                counts[step] = counts.get(step, 0) + int(done)
    return rows


def row_names(view: DatasetView) -> dict[int, list[str]]:
    """Final-checkpoint episode -> the rows it counts in: its method, and for WTL's
    re-trials ``wtl after <the trial's outcome>``."""
    methods = view.header["methods"]
    after = {retrial: view.label(trial) for trial, retrial in trial_pairs(view)}
    final = view.bank.columns["snapshot_step"] == -1
    names = {}
    for e in np.flatnonzero(final):
        names[int(e)] = [methods[int(view.value("method", e))]]
        if e in after:
            names[int(e)].append(f"wtl after {after[e]}")
    return names


def placed_elsewhere(facts: np.ndarray, slot: int, edge: str) -> str | None:
    """The edges (``a+b``) a pick-and-place episode put object ``slot`` down on, where that
    is not ``edge``; None where it put it on ``edge`` or nowhere."""
    placed = facts[PLACED].reshape(2, len(EDGES))[slot]
    if not placed.any() or placed[EDGES.index(edge)]:
        return None
    return "+".join(EDGES[i] for i in np.flatnonzero(placed))


def wrong_edges(view: DatasetView, slots: np.ndarray, facts: np.ndarray) -> dict[str, Counter]:
    """Row -> counts of ``demo's edge -> edges touched`` over the pick-and-place episodes that
    put the target object down on an edge but not on the demo's."""
    edges: dict[str, Counter] = {}
    for e, names in row_names(view).items():
        task = view.task(e).facts
        if task["family"] != "pick_place":
            continue
        touched = placed_elsewhere(facts[e], int(slots[e]), task["edge"])
        if touched is None:
            continue
        for name in names:
            edges.setdefault(name, Counter())[f"{task['edge']} -> {touched}"] += 1
    return edges


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("rollouts", type=Path, help="a gripper_rollouts dataset version")
    args = parser.parse_args()
    view = DatasetView.open(args.rollouts)
    if "target_slot" not in view.info["features"]:
        raise SystemExit(f"{args.rollouts}: no target_slot column (not a gripper rollouts set)")
    slots = per_episode(args.rollouts, "target_slot", "first")[:, 0]
    facts = per_episode(args.rollouts, "episode_facts", "last")
    rows = table(view, slots, facts)
    print("| family | episodes of | n | reached target | lifted it | placed on an edge | success |")
    print("|---|---|---|---|---|---|---|")
    for (family, name), c in sorted(rows.items()):
        steps = [c.get(step, "") for step in ("reached", "lifted", "placed", "success")]
        print("| " + " | ".join(map(str, [family, name, c["episodes"], *steps])) + " |")
    print("\n| pick and place on another edge than the demo's | n | demo's edge -> touched |")
    print("|---|---|---|")
    for name, counts in sorted(wrong_edges(view, slots, facts).items()):
        detail = ", ".join(f"{k} {n}" for k, n in counts.most_common())
        print(f"| {name} | {sum(counts.values())} | {detail} |")


if __name__ == "__main__":
    main()
