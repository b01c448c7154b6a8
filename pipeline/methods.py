"""The methods this project compares, in one table: every other place derives from it.

A method is what a results row names: a policy trained by a stage (BC, MIL, MAML MIL, the
WTL trial and re-trial policies), the scripted expert, or BC + SAC (fine-tuned per task).
The table's order is the order of results tables and plots.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Phase = Literal["single", "trial", "retrial"]
PHASES: tuple[Phase, ...] = ("single", "trial", "retrial")


@dataclass(frozen=True)
class Method:
    name: str  # stages.yaml's `policy:` value, the key of results rows and rollout inputs
    label: str  # how tables and plots name it
    code: int | None  # its value in the rollouts datasets' `method` column (None: not rolled out)
    phase: Phase  # single episode, WTL's trial (Phase I) or re-trial (Phase II)
    policy_type: str | None = None  # the LeRobot policy type of its checkpoints
    trainer: str | None = None  # the stage function that trains it
    needs: str | None = None  # the method whose episodes it conditions on (the re-trial's trial)


# Stored codes are append-only: a code keeps its meaning in datasets already written.
METHODS: tuple[Method, ...] = (
    Method("bc", "BC", 0, "single", "wtl_bc", "train_policy"),
    Method("mil", "MIL", 1, "single", "wtl_mil", "train_policy"),
    Method("mil_maml", "MIL (MAML)", 5, "single", "wtl_mil_maml", "train_policy"),
    Method("wtl_trial", "WTL trial (Phase I)", 2, "trial", "wtl_trial", "train_policy"),
    Method("wtl", "WTL (Phase II)", 3, "retrial", "wtl_retrial", "train_retrial", "wtl_trial"),
    Method("bc_sac", "BC + SAC", None, "single"),
    Method("expert", "expert", 4, "single"),
)
BY_NAME = {m.name: m for m in METHODS}
BY_CODE = {m.code: m for m in METHODS if m.code is not None}
BY_POLICY_TYPE = {m.policy_type: m for m in METHODS if m.policy_type}
POLICY_METHODS = tuple(m.name for m in METHODS if m.policy_type)  # rolled out from checkpoints
# paired differences the results report (a claim that A beats B cites A - B's interval)
DIFFERENCES = (("wtl", "mil"), ("mil", "bc"), ("wtl", "mil_maml"), ("mil_maml", "bc"))


def method(name: str) -> Method:
    if name not in BY_NAME:
        raise ValueError(f"unknown method {name!r}; known: {', '.join(BY_NAME)}")
    return BY_NAME[name]


def trained_by(trainer: str) -> tuple[str, ...]:
    """The methods a training stage function trains (its ``policy`` param's choices)."""
    return tuple(m.name for m in METHODS if m.trainer == trainer)


def label(name: str) -> str:
    return BY_NAME[name].label if name in BY_NAME else name


def order(name: str) -> int:
    """Sort key: the table's order, unknown names last."""
    names = [m.name for m in METHODS]
    return names.index(name) if name in names else len(names)


def code_labels() -> dict[int, str]:
    """``method`` column value -> method name (what a rollouts dataset's card documents)."""
    return {code: m.name for code, m in sorted(BY_CODE.items())}
