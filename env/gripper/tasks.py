"""Gripper tasks (paper appendix A.2): four families, two types each, one object set per task.

A task fixes what the demonstration shows -- which object (slot) or button (colour) it acts
on, where it places, and the scene layout it is shown in -- and the rule the agent must
follow after the scene is re-arranged (objects change sides, buttons swap places):

| family     | type 1 (by side / place)                  | type 2 (by identity)           |
| ---------- | ----------------------------------------- | ------------------------------ |
| button     | press the button on the demo's side       | press the demo's colour        |
| grasp      | lift the object on the demo's side        | lift the demo's object         |
| slide      | push the object on the demo's side into   | push the demo's object A into  |
|            | the other                                 | object B                       |
| pick_place | the demo's object to the near / far edge  | ... to the left / right edge   |

Object slots are ordered by identity (slot 0 = the set's first object) and buttons by colour
(0 = red), so "by identity" keeps the slot and "by side" takes the other slot once the
objects have changed sides. ``arrangement`` says which scene an episode is in: the
demonstration's ``original`` layout or the ``swapped`` one every later episode sees.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np

from env.gripper.objects import N_SETS, object_set, object_sets

FAMILIES = ("button", "grasp", "slide", "pick_place")
TASK_TYPES = (1, 2)
ARRANGEMENTS = ("original", "swapped")
PLACE_EDGES = {1: ("near", "far"), 2: ("left", "right")}  # pick and place edges per type


@dataclass(frozen=True)
class Target:
    """What counts as success in one arrangement: a slot (object or button) and an edge."""

    slot: int  # object slot (button colour for the button family) acted on
    edge: str | None = None  # pick and place only

    @property
    def other(self) -> int:
        return 1 - self.slot


@dataclass(frozen=True)
class GripperTask:
    family: str
    task_type: int
    object_set: int
    demo_slot: int  # the object (or button colour) the demonstration acts on
    layout_seed: int  # the demonstration's scene layout
    edge: str | None = None  # pick and place: the edge the demonstration places at
    arrangement: str = "swapped"

    def __post_init__(self):
        if self.family not in FAMILIES:
            raise ValueError(f"gripper task family {self.family!r}: expected one of {FAMILIES}")
        if self.task_type not in TASK_TYPES:
            raise ValueError(f"gripper task_type {self.task_type!r}: expected 1 or 2")
        if not 0 <= self.object_set < N_SETS:
            raise ValueError(f"gripper object_set {self.object_set}: expected 0..{N_SETS - 1}")
        if self.demo_slot not in (0, 1):
            raise ValueError(f"gripper demo_slot {self.demo_slot!r}: expected 0 or 1")
        if self.arrangement not in ARRANGEMENTS:
            raise ValueError(f"gripper arrangement {self.arrangement!r}: one of {ARRANGEMENTS}")
        edges = PLACE_EDGES[self.task_type] if self.family == "pick_place" else (None,)
        if self.edge not in edges:
            raise ValueError(
                f"gripper {self.family} type {self.task_type}: edge {self.edge!r} not in {edges}"
            )

    @property
    def name(self) -> str:
        return f"{self.family}_{self.task_type}"

    @property
    def by_side(self) -> bool:
        """Does the rule follow the side (type 1 of button, grasp, slide)?"""
        return self.task_type == 1 and self.family != "pick_place"

    def target(self) -> Target:
        """The slot (and edge) that succeeds in this task's ``arrangement``."""
        moved = self.arrangement == "swapped" and self.by_side
        return Target(1 - self.demo_slot if moved else self.demo_slot, self.edge)

    def in_arrangement(self, arrangement: str) -> GripperTask:
        return replace(self, arrangement=arrangement)

    def objects(self) -> tuple[str, str]:
        return object_set(self.object_set).names

    def describe(self) -> str:
        names = self.objects()
        a, b = names[self.demo_slot], names[1 - self.demo_slot]
        button = ("red", "blue")[self.demo_slot]
        rule = {
            ("button", 1): f"press the button on the side the demo pressed ({button})",
            ("button", 2): f"press the {button} button",
            ("grasp", 1): f"lift the object on the side of the demo's ({a})",
            ("grasp", 2): f"lift the {a}",
            ("slide", 1): f"push the object on the side of the demo's ({a}) into the other",
            ("slide", 2): f"push the {a} into the {b}",
            ("pick_place", 1): f"put the {a} on the {self.edge} edge",
            ("pick_place", 2): f"put the {a} on the {self.edge} edge",
        }[(self.family, self.task_type)]
        return f"{self.name}: {rule}"

    def to_dict(self) -> dict[str, Any]:
        facts = asdict(self)
        facts.pop("arrangement")  # an episode's, not the task's: stored per frame
        facts["objects"] = list(self.objects())
        return facts

    @classmethod
    def from_any(cls, task: GripperTask | dict) -> GripperTask:
        if isinstance(task, GripperTask):
            return task
        if not isinstance(task, dict):
            raise ValueError(f"gripper task must be a GripperTask or a dict, got {task!r}")
        fields = ("family", "task_type", "object_set", "demo_slot", "layout_seed")
        missing = [f for f in fields if f not in task]
        if missing:
            raise ValueError(f"gripper task is missing {missing}: {task!r}")
        return cls(
            family=str(task["family"]),
            task_type=int(task["task_type"]),
            object_set=int(task["object_set"]),
            demo_slot=int(task["demo_slot"]),
            layout_seed=int(task["layout_seed"]),
            edge=task.get("edge"),
            arrangement=str(task.get("arrangement", "swapped")),
        )

    @classmethod
    def sample(
        cls, rng: np.random.Generator, family: str, task_type: int, object_set: int
    ) -> GripperTask:
        edge = None
        if family == "pick_place":
            edge = PLACE_EDGES[task_type][int(rng.integers(2))]
        return cls(
            family=family,
            task_type=task_type,
            object_set=object_set,
            demo_slot=int(rng.integers(2)),
            layout_seed=int(rng.integers(2**31)),
            edge=edge,
        )

    @classmethod
    def draw(cls, rng: np.random.Generator) -> GripperTask:
        """Any task of the suite: family, type and object set drawn too (a bare env's)."""
        family = FAMILIES[int(rng.integers(len(FAMILIES)))]
        task_type = TASK_TYPES[int(rng.integers(len(TASK_TYPES)))]
        return cls.sample(rng, family, task_type, int(rng.integers(N_SETS)))


def task_suite(seed: int = 0, extra_train_tasks: int = 0) -> list[tuple[str, GripperTask]]:
    """The paper's 768 tasks: every object set x family x type, with its split.

    Sets 0-85 are meta-train, 86-90 meta-val and 91-95 meta-test (their objects are unseen).
    ``extra_train_tasks`` more meta-train tasks per (set, family, type) follow the 768 (which
    stay the same): new layouts, the demo slot alternating from the paper task's. With one
    task per (set, family, type) the demonstrated object tells a set's two types apart, so a
    policy can memorise the type per training set instead of reading it from a trial; with
    both slots demonstrated it cannot.
    """
    rng = np.random.default_rng(seed)
    tasks = []
    for objects in object_sets():
        for family in FAMILIES:
            for task_type in TASK_TYPES:
                tasks.append(
                    (objects.split, GripperTask.sample(rng, family, task_type, objects.index))
                )
    extra_rng = np.random.default_rng([seed, 1])
    for split, paper_task in list(tasks):
        if split != "meta_train":
            continue
        for k in range(extra_train_tasks):
            task = GripperTask.sample(
                extra_rng, paper_task.family, paper_task.task_type, paper_task.object_set
            )
            slot = (paper_task.demo_slot + k + 1) % 2
            tasks.append((split, replace(task, demo_slot=slot)))
    return tasks
