"""What the generic stages need to know about an environment suite, in one record per env.

Stages (trials, training, evaluation) read the env id from their input dataset's task table
and look the suite up here; adding an environment means adding one entry, not new stages.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pipeline import reacher_data


@dataclass(frozen=True)
class Suite:
    name: str  # the key of this suite in the results file
    env_id: str
    fps: int
    robot_type: str
    max_steps: int
    task_from_facts: Callable[[dict], Any]
    features: Callable[..., dict[str, dict]]  # features(extra) for a LeRobot dataset
    feature_docs: dict[str, str]
    episode_frames: Callable[..., dict]  # (Episode, TaskRecord, k, **extra) -> frames
    make_expert: Callable[[], Any]  # .batch_policy(tasks) -> act(obs, step)
    metric: str  # the headline metric of results: "return" or "success_rate"
    sample_task: Callable[[Any], dict]  # rng -> task facts (fresh tasks for `wtl eval`)
    group_of: Callable[[dict], str]  # task facts -> a task group name for per-group results


def _reacher() -> Suite:
    from env.reacher import MAX_EPISODE_STEPS, ReacherTask
    from env.reacher_expert import ReacherExpert

    def group(facts: dict) -> str:
        flips = "".join("R" if r else "N" for r in facts["reversed"])
        return f"joints_{flips}"

    return Suite(
        name="reacher",
        env_id="wtl/Reacher-v0",
        fps=reacher_data.FPS,
        robot_type=reacher_data.ROBOT_TYPE,
        max_steps=MAX_EPISODE_STEPS,
        task_from_facts=ReacherTask.from_any,
        features=reacher_data.reacher_features,
        feature_docs=reacher_data.FEATURE_DOCS,
        episode_frames=reacher_data.episode_frames,
        make_expert=ReacherExpert,
        metric="return",
        sample_task=lambda rng: ReacherTask.sample(rng).to_dict(),
        group_of=group,
    )


SUITES: dict[str, Callable[[], Suite]] = {"wtl/Reacher-v0": _reacher}
ENV_TYPES = {"reacher": "wtl/Reacher-v0"}  # short names for `wtl eval --env.type`


def get_suite(env_id: str) -> Suite:
    env_id = ENV_TYPES.get(env_id, env_id)
    if env_id not in SUITES:
        known = sorted(set(SUITES) | set(ENV_TYPES))
        raise ValueError(f"unknown env {env_id!r}; known: {known}")
    return SUITES[env_id]()
