"""What the generic stages need to know about an environment suite: one module per suite.

Each module of this package defines ``SUITE = Suite(...)``: the env id, how its episodes are
stored (LeRobot features), its expert, its metric and task groups. Generic stages (trials,
training, rollouts, scoring) read the env id from their input dataset's task table and look
the suite up here; the modules are found on disk, not imported by name, so no generic
stage's import closure (its code version) holds a suite, and a reacher stage never depends on
the gripper's code. A suite's code enters a generic stage's version through its inputs: the
suite's demos stage imports its suite module. Adding an environment is one module here.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Suite:
    name: str  # "reacher", "gripper": `wtl eval --env.type`, the results key's stem
    env_id: str
    fps: int
    robot_type: str
    max_steps: int
    task_from_facts: Callable[[dict], Any]
    features: Callable[..., dict[str, dict]]  # features(extra, images=...) for a LeRobot dataset
    feature_docs: dict[str, str]
    episode_frames: Callable[..., dict]  # (Episode, TaskRecord, k, env_task=, **extra) -> frames
    # (env tasks, per-episode style seeds) -> the scripted expert's act(obs, step) for a batch
    expert_policy: Callable[[Sequence[Any], Sequence[int]], Callable]
    metric: str  # the headline metric of results: "return" or "success_rate"
    sample_task: Callable[[Any], dict]  # rng -> task facts (fresh tasks for `wtl eval`)
    group_of: Callable[[dict], str]  # task facts -> a task group name for per-group results
    # (task facts, k, rng) -> the env task the k-th demonstration runs in: the gripper shows
    # demo 0 in the original layout, later ones swapped; the reacher's demonstrator has a
    # joint orientation of its own, drawn from ``rng``
    demo_task: Callable[[dict, int, np.random.Generator], Any] | None = None
    # (actions an actor commanded, the env task it acted in, the agent's task) -> the agent's
    # command for the same effect; None where every actor has the agent's body
    agent_action: Callable[[np.ndarray, Any, Any], np.ndarray] | None = None
    info_keys: tuple[str, ...] = ()  # per-step info entries episode_frames needs
    scene_sketch: Callable[[Any], dict] | None = None  # states -> named ScenePoints (viewers)
    group_name: str = "group"  # what group_of groups by: results carry per_<group_name>
    outcome_labels: tuple[str, ...] | None = None  # names of the datasets' `outcome` values
    # camera frames (N, H, W, 3) -> the vision policies' view (N, 3, 100, 100); None: no camera
    policy_view: Callable[[np.ndarray], np.ndarray] | None = None

    def demonstration_task(self, facts: dict, k: int, rng: np.random.Generator) -> Any:
        if self.demo_task is None:
            return self.task_from_facts(facts)
        return self.demo_task(facts, k, rng)

    @property
    def has_camera(self) -> bool:
        return self.policy_view is not None


@cache
def registered_suites() -> dict[str, Suite]:
    """env id -> Suite, from every module of this package (imported once per process)."""
    found: dict[str, Suite] = {}
    for module in pkgutil.iter_modules(__path__, f"{__name__}."):
        suite = getattr(importlib.import_module(module.name), "SUITE", None)
        if isinstance(suite, Suite):
            found[suite.env_id] = suite
    return found


def get_suite(key: str) -> Suite:
    """The suite of an env id (``wtl/Reacher-v0``) or a suite name (``reacher``)."""
    suites = registered_suites()
    if key in suites:
        return suites[key]
    by_name = {s.name: s for s in suites.values()}
    if key in by_name:
        return by_name[key]
    known = sorted(set(suites) | set(by_name))
    raise ValueError(f"unknown env {key!r}; known: {known}")


def suite_names() -> list[str]:
    return sorted(s.name for s in registered_suites().values())


__all__ = ["Suite", "get_suite", "registered_suites", "suite_names"]
