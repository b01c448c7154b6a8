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
    make_expert: Callable[[int | None], Any]  # seed -> .batch_policy(tasks) -> act(obs, step)
    metric: str  # the headline metric of results: "return" or "success_rate"
    sample_task: Callable[[Any], dict]  # rng -> task facts (fresh tasks for `wtl eval`)
    group_of: Callable[[dict], str]  # task facts -> a task group name for per-group results
    # the env task of a task's k-th demonstration (the gripper shows demo 0 in the original
    # layout, every later episode in a swapped one)
    demo_task: Callable[[dict, int], Any] | None = None
    info_keys: tuple[str, ...] = ()  # per-step info entries episode_frames needs
    scene_sketch: Callable[[Any], dict] | None = None  # states -> named ScenePoints (viewers)
    group_name: str = "group"  # what group_of groups by: results carry per_<group_name>
    outcome_labels: tuple[str, ...] | None = None  # names of the datasets' `outcome` values
    vision_name: str | None = None  # the results key of vision policies' evaluations

    def demonstration_task(self, facts: dict, k: int) -> Any:
        return self.demo_task(facts, k) if self.demo_task else self.task_from_facts(facts)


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
        make_expert=lambda _seed=None: ReacherExpert(),  # deterministic: no seed needed
        metric="return",
        sample_task=lambda rng: ReacherTask.sample(rng).to_dict(),
        group_of=group,
        scene_sketch=reacher_data.scene_sketch,
        group_name="reversal",
    )


def _gripper() -> Suite:
    from env.gripper.env import MAX_EPISODE_STEPS
    from env.gripper.expert import GripperExpert
    from env.gripper.outcomes import OUTCOMES
    from env.gripper.tasks import FAMILIES, TASK_TYPES, GripperTask
    from pipeline import gripper_data

    def demo_task(facts: dict, k: int) -> GripperTask:
        arrangement = "original" if k == 0 else "swapped"
        return GripperTask.from_any(facts).in_arrangement(arrangement)

    def sample_task(rng) -> dict:
        from env.gripper.objects import object_sets

        test_sets = [s.index for s in object_sets() if s.split == "meta_test"]
        family = FAMILIES[int(rng.integers(len(FAMILIES)))]
        task_type = TASK_TYPES[int(rng.integers(2))]
        object_set = test_sets[int(rng.integers(len(test_sets)))]
        return GripperTask.sample(rng, family, task_type, object_set).to_dict()

    return Suite(
        name="gripper_state",
        vision_name="gripper_vision",
        env_id="wtl/Gripper-v0",
        fps=gripper_data.FPS,
        robot_type=gripper_data.ROBOT_TYPE,
        max_steps=MAX_EPISODE_STEPS,
        task_from_facts=GripperTask.from_any,
        features=gripper_data.gripper_features,
        feature_docs=gripper_data.FEATURE_DOCS,
        episode_frames=gripper_data.episode_frames,
        make_expert=GripperExpert,
        metric="success_rate",
        sample_task=sample_task,
        group_of=lambda facts: str(facts["family"]),
        demo_task=demo_task,
        info_keys=gripper_data.INFO_KEYS,
        scene_sketch=gripper_data.scene_sketch,
        outcome_labels=OUTCOMES,
        group_name="family",
    )


SUITES: dict[str, Callable[[], Suite]] = {"wtl/Reacher-v0": _reacher, "wtl/Gripper-v0": _gripper}
ENV_TYPES = {"reacher": "wtl/Reacher-v0", "gripper": "wtl/Gripper-v0"}  # `wtl eval --env.type`


def get_suite(env_id: str) -> Suite:
    env_id = ENV_TYPES.get(env_id, env_id)
    if env_id not in SUITES:
        known = sorted(set(SUITES) | set(ENV_TYPES))
        raise ValueError(f"unknown env {env_id!r}; known: {known}")
    return SUITES[env_id]()
