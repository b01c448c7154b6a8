"""Does pi_II read its trial's outcome? The same re-trials after the same trials, told the
opposite (or after the expert's trial).

For every training seed of a gripper rollouts stage's inputs and each of its repeats,
Algorithm 2 again as the stage ran it (its demos, reset seeds, final checkpoints and thread
count, so pi_I's trials and pi_II's re-trials are the stage's own episodes), then pi_II
once more after the same trials with their outcome flipped: a successful trial shown as
failed (success -1, reward 0 at every step), a failed one as successful (success +1,
reward 1 at its last step, as the env gives it). The trial's states and actions stay as
they were; a successful gripper trial also ends early, which pi_II could read. A pi_II
that reads the signal repeats a successful trial and changes course after a failed one;
told the opposite, it should do the opposite.

``--given expert`` gives pi_II the scripted expert's episode in the trial's own layout (its
reset seed) in place of pi_I's trial: a successful trial that does the task exactly, so a
re-trial that still fails did not follow it. ``--given expert_demo`` keeps pi_I's trial and
gives that same expert episode as the demo instead, to pi_II and (as the control) to MIL: a
demo in the layout the re-trial is scored in, so a policy that still misses the edge does
not read it from a demo even there. The pick-and-place episodes that put the right object
on another edge than the demo's are counted both ways.

    uv run python benchmarks/trial_signal.py OUT/gripper_rollouts/<version> \
        [--given opposite|expert|expert_demo]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections import Counter, defaultdict
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
import torch
from lerobot.policies.pretrained import PreTrainedPolicy

from env.gripper.outcomes import OUTCOMES, PLACED
from env.gripper.scene import EDGES
from pipeline.checkpoints import resolve_device
from pipeline.meta_test import (
    Demos,
    ProtocolSeeds,
    pad_episodes,
    protocol_seeds,
    run_meta_test,
)
from pipeline.stages.meta_test_rollouts import (
    RolloutsParams,
    _setting,
    _uses_images,
    common_seeds,
    seed_policies,
)
from pipeline.suites.gripper import episode_outcome
from policies.contextual.episodes import PaddedEpisodes

METHODS = ["wtl_trial", "wtl"]


def flipped(trials: PaddedEpisodes) -> PaddedEpisodes:
    """The same trials with the opposite outcome signal (success and rewards)."""
    rewards = np.zeros_like(trials.rewards)
    failed = ~np.asarray(trials.success, dtype=bool)
    rewards[np.flatnonzero(failed), np.asarray(trials.lengths)[failed] - 1] = 1.0
    return PaddedEpisodes(
        trials.states, trials.actions, rewards, trials.lengths, failed, trials.images
    )


def expert_trials(setting, seeds: ProtocolSeeds):
    """The expert's episodes on the trials' reset seeds (the layouts pi_I's trials had)."""
    at_trials = dataclasses.replace(seeds, final=seeds.trial)
    run = run_meta_test(setting.suite, setting.envs, setting.demos, {}, at_trials)
    return run.episodes["expert"]


def demos_in_trial_layout(setting, seeds: ProtocolSeeds) -> Demos:
    """The tasks' demos with the expert's episodes in the trials' layouts as their episodes."""
    shown = pad_episodes(expert_trials(setting, seeds), setting.suite.policy_view)
    return dataclasses.replace(setting.demos, episodes=shown)


PLACEMENTS = (
    "right object, demo's edge",
    "right object, other edge",
    "other object, demo's edge",
    "other object, other edge",
    "nothing placed",
)
# the task done (a pick-and-place success is the right object on the demo's edge), and the
# right object put down, but not on the demo's edge
DONE, ELSEWHERE = PLACEMENTS[:2]


def placement(task, facts: np.ndarray) -> str:
    """Which object a pick-and-place episode put down (the target or the other) and whether
    on the demo's edge: the edge read apart from the object."""
    placed = facts[PLACED].reshape(2, len(EDGES))
    slot = task.target().slot
    edge = EDGES.index(task.target().edge)
    for which, row in (("right object", placed[slot]), ("other object", placed[1 - slot])):
        if row.any():
            where = "demo's edge" if row[edge] else "other edge"
            return f"{which}, {where}"
    return "nothing placed"


def inputs_of(rollouts: Path) -> tuple[dict[str, Path], RolloutsParams]:
    lineage = json.loads((rollouts / "meta" / "wtl_lineage.json").read_text())
    out = rollouts.parents[1]
    inputs = {role: out / ref["stage"] / ref["version"] for role, ref in lineage["inputs"].items()}
    missing = [role for role in ["demos", *METHODS] if role not in inputs]
    if missing:
        raise SystemExit(f"{rollouts}: the rollouts stage has no {', '.join(missing)} input")
    return inputs, RolloutsParams(**lineage["params"])


def per_seed(
    inputs: dict[str, Path], params: RolloutsParams, task_ids: Sequence[int], methods: list[str]
) -> Iterator[tuple[dict[str, PreTrainedPolicy], ProtocolSeeds]]:
    """Per training seed the rollouts stage's methods share and per run of Algorithm 2
    (``params.repeats``): their final checkpoints and the run's seeds, as the stage drew them."""
    device = resolve_device(params.device)
    for seed in common_seeds(inputs, methods):
        policies = seed_policies(inputs, methods, seed, device)
        for repeat in range(params.repeats):
            yield policies, protocol_seeds(params.seed, task_ids, seed, repeat=repeat)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("rollouts", type=Path, help="a gripper rollouts stage's output dir")
    parser.add_argument(
        "--threads", type=int, default=1, help="torch threads: the stage's (`wtl run --threads`)"
    )
    parser.add_argument(
        "--given",
        choices=["opposite", "expert", "expert_demo"],
        default="opposite",
        help="pi_II's second run: after pi_I's trial told the opposite, after the expert's in "
        "the trial's layout, or after pi_I's trial with that expert episode as the demo",
    )
    args = parser.parse_args()
    # the keypoint envs' encoder sums in the thread count's order, and a closed-loop episode
    # follows every last bit: at another count the episodes are not the stage's
    torch.set_num_threads(args.threads)
    inputs, params = inputs_of(args.rollouts)
    setting = _setting(params, inputs, _uses_images(inputs, METHODS))
    if setting.suite.name != "gripper":
        raise SystemExit(
            f"{args.rollouts}: a {setting.suite.name} dataset; this reads gripper outcomes"
        )
    tasks = [setting.suite.task_from_facts(f) for f in setting.demos.facts]

    def outcomes(episodes) -> list[str]:
        return [
            episode_outcome(task, e.infos["episode_facts"][-1])
            for task, e in zip(tasks, episodes, strict=True)
        ]

    def tally(episodes) -> Counter:
        """Episodes and successes; on pick and place also what was put down where
        (``placement``; its ``DONE`` row is the family's successes)."""
        counts = Counter(n=len(episodes), success=sum(bool(e.success) for e in episodes))
        for task, e in zip(tasks, episodes, strict=True):
            if task.family == "pick_place":
                counts["pick_place"] += 1
                counts[placement(task, e.infos["episode_facts"][-1])] += 1
        return counts

    given_name = {
        "opposite": "told the opposite",
        "expert": "after the expert's",
        "expert_demo": "expert's as demo",
    }[args.given]
    methods = [*METHODS, "mil"] if args.given == "expert_demo" else METHODS
    pairs = Counter()  # (trial outcome, re-trial as run, re-trial given the other trial)
    tallies: dict[tuple[str, str], Counter] = defaultdict(Counter)  # (method, run): tally()
    try:
        for policies, seeds in per_seed(inputs, params, setting.demos.task_ids, methods):
            run = run_meta_test(
                setting.suite, setting.envs, setting.demos, policies, seeds, include_expert=False
            )
            demos, again = setting.demos, {"wtl": policies["wtl"]}
            shown = (
                expert_trials(setting, seeds)
                if args.given == "expert"
                else run.episodes["wtl_trial"]
            )
            trials = pad_episodes(shown, setting.suite.policy_view)
            if args.given == "opposite":
                trials = flipped(trials)
            elif args.given == "expert_demo":
                demos, again["mil"] = demos_in_trial_layout(setting, seeds), policies["mil"]
            told = run_meta_test(
                setting.suite,
                setting.envs,
                demos,
                again,
                seeds,
                include_expert=False,
                trials=trials,
            )
            for name, policy_run in (("as run", run), (given_name, told)):
                for method in again:
                    tallies[method, name].update(tally(policy_run.episodes[method]))
            pairs.update(
                zip(
                    outcomes(run.episodes["wtl_trial"]),
                    outcomes(run.episodes["wtl"]),
                    outcomes(told.episodes["wtl"]),
                    strict=True,
                )
            )
    finally:
        setting.envs.close()

    total = sum(pairs.values())
    print(f"{args.rollouts}: {total} trial / re-trial pairs")
    print("  re-trial outcomes (missed / wrong / success) by the trial's outcome:")
    print(f"  {'trial':<16} {'n':>4}   {'as run':>15}   {given_name:>17}   changed")
    for trial in OUTCOMES:
        rows = {k: v for k, v in pairs.items() if k[0] == trial}
        n = sum(rows.values())
        as_run = [sum(v for k, v in rows.items() if k[1] == o) for o in OUTCOMES]
        told = [sum(v for k, v in rows.items() if k[2] == o) for o in OUTCOMES]
        changed = sum(v for k, v in rows.items() if k[1] != k[2])
        print(
            f"  {trial:<16} {n:>4}   {' / '.join(map(str, as_run)):>15}   "
            f"{' / '.join(map(str, told)):>17}   {changed}"
        )
    for method in dict.fromkeys(m for m, _ in tallies):
        run_tally, given_tally = tallies[method, "as run"], tallies[method, given_name]
        print(
            f"  {method}: success {run_tally['success'] / run_tally['n']:.3f} as run, "
            f"{given_tally['success'] / given_tally['n']:.3f} {given_name}; pick and place "
            f"(of {run_tally['pick_place']}) successes {run_tally[DONE]} / "
            f"{given_tally[DONE]}, the right object on another edge than the demo's "
            f"{run_tally[ELSEWHERE]} / {given_tally[ELSEWHERE]}"
        )
    print("  pick and place, what was put down where:")
    print(f"  {'':<22}" + "".join(f"{p:>27}" for p in PLACEMENTS))
    for (method, name), counts in tallies.items():
        print(f"  {method + ', ' + name:<22}" + "".join(f"{counts[p]:>27}" for p in PLACEMENTS))


if __name__ == "__main__":
    main()
