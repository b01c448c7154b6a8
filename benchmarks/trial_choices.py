"""Which object do the trial policy's trials go to, on the tasks it trained on and on held-out
ones? A check for task types memorised instead of read.

A gripper task's type (act on the demo's object, or at the demo's place) is not in its demo:
objects swap after it, and only a trial's outcome tells the two apart. A trial policy that
cannot know the type chooses the right object about as often on meta-train tasks as on
held-out ones. One that does much better on meta-train has learnt each training object
set's type from the demo (with one task per set, family and type, the demo's slot gives it
away; `gripper_demos.extra_train_tasks` adds tasks that break the link), and then pi_II,
meta-trained on those trials, has little reason to read its trial's outcome.

Per family: the trials' outcomes (missed object / wrong object / success) and the share on
the right object (missed or success). The trials dataset holds pi_I's meta-train trials; a
rollouts dataset's trials (those of WTL's final-checkpoint pairs, `trial_pairs`) are on the
held-out tasks of its split.

    uv run python benchmarks/trial_choices.py OUT/gripper_trials/<v> [OUT/gripper_rollouts/<v>]
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

from env.gripper.outcomes import OUTCOMES
from pipeline.viz import DatasetView, is_evaluation, trial_pairs


def trial_episodes(view: DatasetView) -> list[int]:
    """The trials of a dataset: all of a trials dataset's episodes; of a rollouts dataset,
    the trials of WTL's final-checkpoint pairs (the outcome matrix's rows)."""
    if is_evaluation(view):
        return [trial for trial, _ in trial_pairs(view)]
    return list(range(view.num_episodes))


def choices(view: DatasetView) -> dict[tuple[str, str], Counter]:
    """(split, family) -> outcome counts of the dataset's trials; family "all" sums them."""
    rows: dict[tuple[str, str], Counter] = {}
    for e in trial_episodes(view):
        task, label = view.task(e), view.label(e)
        for family in (task.facts["family"], "all"):
            rows.setdefault((task.split, family), Counter())[label] += 1
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("datasets", type=Path, nargs="+", help="gripper trials / rollouts dirs")
    args = parser.parse_args()
    print("| dataset | split | family | trials | missed / wrong / success | on the right object |")
    print("|---|---|---|---|---|---|")
    for root in args.datasets:
        view = DatasetView.open(root)
        for (split, family), counts in sorted(choices(view).items()):
            n = sum(counts.values())
            outcomes = " / ".join(str(counts[o]) for o in OUTCOMES)
            right = (n - counts["wrong_object"]) / n
            cells = [root.parent.name, split, family, n, outcomes, f"{right:.2f}"]
            print("| " + " | ".join(map(str, cells)) + " |")


if __name__ == "__main__":
    main()
