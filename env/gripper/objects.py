"""The kitchenware object library: procedurally generated objects and the 96 object sets.

Every object is a composition of MuJoCo primitives (cylinders, boxes, capsules, spheres) in
its own frame, with the origin at the centre of its base, so an object resting on the table
has z = 0. Twelve kinds (mugs, cups, bowls, bottles, plates, boxes, cans, teapots, jars, pots,
glasses, tins), each drawn with its own sizes, colour, mass and friction; all fit between the
gripper's fingers along their grasp axis. The library and the sets are a pure function of a
seed, and every object has a stable name (``mug_03``).

Object sets (pairs) follow the paper's protocol: 96 sets, 86 for meta-training from 80
objects, and 5 + 5 held-out sets for meta-validation and meta-test whose 20 objects appear in
no training set (the paper tests on new, held-out objects).
"""

from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass
from functools import cache

import numpy as np

KINDS = (
    "mug",
    "cup",
    "bowl",
    "bottle",
    "plate",
    "box",
    "can",
    "teapot",
    "jar",
    "pot",
    "glass",
    "tin",
)
N_OBJECTS = 100
N_SETS = 96
HELD_OUT_SETS = 5  # per held-out split (meta-val, meta-test)
LIBRARY_SEED = 20191001
MAX_GRASP_WIDTH = 0.11  # the fingers open to 13.2 cm; keep 1 cm clearance per side
FINGER_REACH = 0.085  # the palm must stay above the object's top: grasp at most this far down


@dataclass(frozen=True)
class Part:
    """One primitive geom of an object, in the object's frame (MuJoCo size conventions)."""

    type: str  # "cylinder" | "box" | "capsule" | "sphere"
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    fromto: tuple[float, ...] | None = None  # capsules


@dataclass(frozen=True)
class KitchenObject:
    name: str
    kind: str
    parts: tuple[Part, ...]
    rgba: tuple[float, float, float, float]
    mass: float  # kg
    friction: float  # sliding friction coefficient
    height: float  # top of the object above its base
    radius: float  # horizontal extent from the axis (including handles): for clearances
    grasp_width: float  # extent across the fingers at the grasp height (grasp axis = local x)
    grasp_height: float  # where the fingertips close, above the base

    def to_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "mass": self.mass, "friction": self.friction}


@dataclass(frozen=True)
class ObjectSet:
    index: int
    split: str  # "meta_train" | "meta_val" | "meta_test"
    objects: tuple[KitchenObject, KitchenObject]

    @property
    def names(self) -> tuple[str, str]:
        return (self.objects[0].name, self.objects[1].name)


def _cyl(r: float, h: float, z0: float = 0.0) -> Part:
    return Part("cylinder", (r, h / 2), (0.0, 0.0, z0 + h / 2))


def _box(hx: float, hy: float, hz: float, x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Part:
    return Part("box", (hx, hy, hz), (x, y, z))


def _build(kind: str, u) -> tuple[tuple[Part, ...], float, float, float, float]:
    """Parts, height, radius, grasp width and grasp height of one object of ``kind``.

    ``u(lo, hi)`` draws a uniform number. Handles and spouts stick out along local y, so the
    grasp axis (local x) is always clear of them.
    """
    if kind in ("can", "glass", "tin"):
        r, h = {"can": (u(0.026, 0.036), u(0.07, 0.12)), "glass": (u(0.023, 0.029), u(0.08, 0.12)),
                "tin": (u(0.038, 0.048), u(0.035, 0.05))}[kind]  # fmt: skip
        return (_cyl(r, h),), h, r, 2 * r, min(0.5 * h, 0.035)
    if kind == "cup":
        r, h = u(0.026, 0.034), u(0.07, 0.1)
        parts = (_cyl(r - 0.005, 0.5 * h), _cyl(r, 0.5 * h, 0.5 * h))
        return parts, h, r, 2 * (r - 0.005), min(0.3 * h, 0.03)
    if kind == "mug":
        r, h = u(0.03, 0.04), u(0.07, 0.1)
        handle = _box(0.005, 0.012, 0.3 * h, y=r + 0.011, z=0.5 * h)
        return (_cyl(r, h), handle), h, r + 0.023, 2 * r, min(0.5 * h, 0.035)
    if kind == "bottle":
        r, hb = u(0.025, 0.032), u(0.08, 0.11)
        neck = _cyl(0.011, 0.035, hb)
        cap = _cyl(0.013, 0.012, hb + 0.035)
        return (_cyl(r, hb), neck, cap), hb + 0.047, r, 2 * r, 0.035
    if kind == "bowl":
        rb, r, h = u(0.024, 0.03), u(0.042, 0.05), u(0.028, 0.04)
        parts = (_cyl(rb, 0.012), _cyl(r, h, 0.012))
        return parts, 0.012 + h, r, 2 * r, 0.012 + 0.5 * h
    if kind == "plate":
        r, h = u(0.045, 0.052), u(0.024, 0.03)
        parts = (_cyl(0.7 * r, 0.008), _cyl(r, h - 0.008, 0.008))
        return parts, h, r, 2 * r, 0.6 * h
    if kind == "box":
        hx, hy, hz = u(0.02, 0.03), u(0.03, 0.05), u(0.035, 0.06)
        return (_box(hx, hy, hz, z=hz),), 2 * hz, math.hypot(hx, hy), 2 * hx, min(hz, 0.035)
    if kind == "teapot":
        r, h = u(0.036, 0.044), u(0.055, 0.075)
        lid = _cyl(0.6 * r, 0.012, h)
        knob = Part("sphere", (0.01,), (0.0, 0.0, h + 0.018))
        spout = Part("capsule", (0.007,), (0, 0, 0), (0, r - 0.005, 0.35 * h, 0, r + 0.03, 0.8 * h))
        handle = _box(0.005, 0.01, 0.3 * h, y=-(r + 0.01), z=0.5 * h)
        parts = (_cyl(r, h), lid, knob, spout, handle)
        return parts, h + 0.028, r + 0.035, 2 * r, min(0.5 * h, 0.035)
    if kind == "jar":
        r, h = u(0.03, 0.038), u(0.06, 0.09)
        lid = _cyl(r + 0.003, 0.015, h)
        return (_cyl(r, h), lid), h + 0.015, r + 0.003, 2 * r, min(0.5 * h, 0.035)
    if kind == "pot":
        r, h = u(0.038, 0.046), u(0.045, 0.065)
        handles = tuple(_box(0.006, 0.014, 0.006, y=s * (r + 0.012), z=0.8 * h) for s in (-1, 1))
        return (_cyl(r, h), *handles), h, r + 0.026, 2 * r, min(0.45 * h, 0.03)
    raise ValueError(f"unknown object kind {kind!r}; known: {KINDS}")


def _colour(rng: np.random.Generator) -> tuple[float, float, float, float]:
    r, g, b = colorsys.hsv_to_rgb(rng.uniform(), rng.uniform(0.35, 0.9), rng.uniform(0.45, 0.95))
    return (round(r, 3), round(g, 3), round(b, 3), 1.0)


@cache
def object_library(seed: int = LIBRARY_SEED) -> tuple[KitchenObject, ...]:
    """``N_OBJECTS`` objects, kinds in turn, named ``<kind>_<nn>``; a pure function of ``seed``."""
    rng = np.random.default_rng(seed)

    def u(lo: float, hi: float) -> float:
        return round(float(rng.uniform(lo, hi)), 4)

    objects, counts = [], dict.fromkeys(KINDS, 0)
    for i in range(N_OBJECTS):
        kind = KINDS[i % len(KINDS)]
        parts, height, radius, width, grasp_height = _build(kind, u)
        assert width <= MAX_GRASP_WIDTH, (kind, width)
        objects.append(
            KitchenObject(
                name=f"{kind}_{counts[kind]:02d}",
                kind=kind,
                parts=parts,
                rgba=_colour(rng),
                mass=u(0.1, 0.35),
                friction=u(0.8, 1.4),
                height=round(height, 4),
                radius=round(radius, 4),
                grasp_width=round(width, 4),
                grasp_height=round(max(grasp_height, height - FINGER_REACH), 4),
            )
        )
        counts[kind] += 1
    return tuple(objects)


@cache
def object_sets(seed: int = LIBRARY_SEED) -> tuple[ObjectSet, ...]:
    """The 96 object pairs: 86 meta-train, then 5 meta-val and 5 meta-test on unseen objects."""
    library = object_library(seed)
    rng = np.random.default_rng(seed + 1)
    order = rng.permutation(len(library))
    n_held = 2 * HELD_OUT_SETS
    train_pool = [library[i] for i in order[: len(library) - 2 * n_held]]
    val_pool = [library[i] for i in order[len(library) - 2 * n_held : len(library) - n_held]]
    test_pool = [library[i] for i in order[len(library) - n_held :]]

    sets: list[ObjectSet] = []
    seen: set[frozenset[str]] = set()
    n_train = N_SETS - 2 * HELD_OUT_SETS
    while len(sets) < n_train:
        a, b = rng.choice(len(train_pool), size=2, replace=False)
        pair = (train_pool[a], train_pool[b])
        key = frozenset(o.name for o in pair)
        if pair[0].kind == pair[1].kind or key in seen:
            continue  # two different kinds per set, every set different
        seen.add(key)
        sets.append(ObjectSet(len(sets), "meta_train", pair))
    for split, pool in (("meta_val", val_pool), ("meta_test", test_pool)):
        for i in range(HELD_OUT_SETS):
            sets.append(ObjectSet(len(sets), split, (pool[2 * i], pool[2 * i + 1])))
    return tuple(sets)


def object_set(index: int, seed: int = LIBRARY_SEED) -> ObjectSet:
    sets = object_sets(seed)
    if not 0 <= index < len(sets):
        raise ValueError(
            f"object set {index} out of range: the library has sets 0..{len(sets) - 1}"
        )
    return sets[index]
