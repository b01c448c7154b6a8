"""The screenshots of docs/viz.md: `wtl viz --serve` views opened in headless Chromium.

    uv run python benchmarks/viz_screenshots.py --out outputs [--preset P] [--views V ...]

Needs the evaluations the views show (``reacher_eval``, ``gripper_eval``) finished in ``--out``
at ``--preset`` and Debian's chromium (``.ci/run`` installs it). Each view is served as a
user serves it, its printed link opened, and the page captured once it has stopped changing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from browser import browser_page, served, settled_screenshot  # noqa: E402


def first_pair(out: Path, preset: str, stage: str, trial_label: str) -> tuple[int, int]:
    """(task, policy seed) of the first WTL pair whose trial had ``trial_label`` and whose
    re-trial succeeded (what the viewer is for); else of the first pair."""
    from pipeline.config import load_config
    from pipeline.runner import output_path
    from pipeline.viz import DatasetView, trial_pairs
    from pipeline.viz_command import scored_dataset

    config = load_config(ROOT / "stages.yaml", preset)
    view = DatasetView.open(scored_dataset(output_path(config, out, stage)))
    pairs = trial_pairs(view)
    wanted = [
        (t, r) for t, r in pairs if view.label(t) == trial_label and view.label(r) == "success"
    ]
    _, retrial = (wanted or pairs)[0]
    return int(view.value("task_id", retrial)), int(view.value("policy_seed", retrial))


def shoot(
    page, args: list[str], out: Path, preset: str, image: Path, at_least_s: float = 90.0
) -> None:
    with served([*args, "--out", str(out), "--preset", preset]) as viz:
        settled_screenshot(page, viz.link, image, timeout_s=at_least_s + 240, at_least_s=at_least_s)
        print(f"{image}: {' '.join(args)}")


def view_args(name: str, out: Path, preset: str) -> list[str]:
    """`wtl viz` arguments of a named view: a task whose trial failed and re-trial succeeded."""
    if name == "gripper_matrix":
        return ["gripper_eval", "--matrix"]
    suite = name.removesuffix("_task")
    failure = {"reacher": "failure", "gripper": "wrong_object"}[suite]
    task, seed = first_pair(out, preset, f"{suite}_eval", failure)
    return [f"{suite}_eval", "--task", str(task), "--seed", str(seed)]


VIEWS = ("reacher_task", "gripper_task", "gripper_matrix")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "outputs")
    parser.add_argument("--preset", default="default")
    parser.add_argument("--images", type=Path, default=ROOT / "docs" / "images")
    parser.add_argument("--views", nargs="+", choices=VIEWS, default=list(VIEWS))
    parser.add_argument(
        "--at-least-s", type=float, default=90.0, help="seconds to wait before a page may settle"
    )
    args = parser.parse_args()
    args.images.mkdir(parents=True, exist_ok=True)
    for name in args.views:
        with browser_page() as page:  # a fresh browser per view: nothing cached between them
            image = args.images / f"viz_{name}.png"
            view = view_args(name, args.out, args.preset)
            shoot(page, view, args.out, args.preset, image, args.at_least_s)


if __name__ == "__main__":
    main()
