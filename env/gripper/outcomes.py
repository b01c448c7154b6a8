"""Success and the failure-analysis outcome of a gripper episode, from its episode facts.

The env accumulates a few facts per episode (who touched what, how high each object got, how
close the gripper came) in a fixed-size vector reported as ``info["episode_facts"]`` every
step. Success (paper appendix A.3) and the outcome classes of the paper's failure analysis
(appendix D: success / performed on the wrong object or place / moved toward the right
object but missed) are both functions of those facts, so the env's reward and the offline
analysis cannot disagree.
"""

from __future__ import annotations

import numpy as np

from env.gripper.scene import EDGES
from env.gripper.tasks import Target

LIFT_HEIGHT = 0.05  # grasping: the object's base this far above the table (m)
PLACE_LIFT_HEIGHT = 0.04  # pick and place: the object must have cleared this height before
APPROACH_RADIUS = 0.06  # "moved toward" an object or button: the gripper came this close (m)

OUTCOMES = ("missed_object", "wrong_object", "success")  # the paper's Table 3 order

# Layout of the facts vector: per slot (object or button colour) values, 18 floats in all.
PRESSED = slice(0, 2)  # the gripper touched button i
LIFTED = slice(2, 4)  # highest base height of object i
SLID = slice(4, 6)  # objects touched while object i had moved more than the other
PLACED = slice(6, 14)  # object i touched edge e after clearing PLACE_LIFT_HEIGHT (i * 4 + e)
REACH_OBJECT = slice(14, 16)  # closest gripper distance to object i's grasp point
REACH_BUTTON = slice(16, 18)  # closest gripper distance to button i
N_FACTS = 18
FACT_NAMES = (
    [f"pressed_{i}" for i in range(2)]
    + [f"lifted_{i}" for i in range(2)]
    + [f"slid_{i}" for i in range(2)]
    + [f"placed_{i}_{e}" for i in range(2) for e in EDGES]
    + [f"reach_object_{i}" for i in range(2)]
    + [f"reach_button_{i}" for i in range(2)]
)


def new_facts() -> np.ndarray:
    facts = np.zeros(N_FACTS)
    facts[REACH_OBJECT] = np.inf
    facts[REACH_BUTTON] = np.inf
    return facts


def _performed(family: str, slot: int, edge: str | None, facts: np.ndarray) -> bool:
    """Did the episode do the family's task on ``slot`` (at ``edge``, or any edge if None)?"""
    if family == "button":
        return bool(facts[PRESSED][slot] > 0)
    if family == "grasp":
        return bool(facts[LIFTED][slot] > LIFT_HEIGHT)
    if family == "slide":
        return bool(facts[SLID][slot] > 0)
    placed = facts[PLACED].reshape(2, len(EDGES))[slot]
    return bool(placed.any() if edge is None else placed[EDGES.index(edge)] > 0)


def is_success(family: str, target: Target, facts: np.ndarray) -> bool:
    return _performed(family, target.slot, target.edge, facts)


def classify(family: str, target: Target, facts: np.ndarray) -> str:
    """One of ``OUTCOMES`` for a finished episode.

    ``wrong_object``: the task was done on the other object / button, or the right object was
    put on a wrong edge, or the gripper went for the other one (came within APPROACH_RADIUS of
    it, and closer than to the right one). Anything else that failed is ``missed_object``.
    """
    facts = np.asarray(facts, dtype=np.float64)
    if facts.shape != (N_FACTS,):
        raise ValueError(f"episode facts: expected {N_FACTS} values, got shape {facts.shape}")
    if is_success(family, target, facts):
        return "success"
    wrong_place = family == "pick_place" and _performed(family, target.slot, None, facts)
    if _performed(family, target.other, None, facts) or wrong_place:
        return "wrong_object"
    reach = facts[REACH_BUTTON] if family == "button" else facts[REACH_OBJECT]
    if reach[target.other] < APPROACH_RADIUS and reach[target.other] < reach[target.slot]:
        return "wrong_object"
    return "missed_object"
