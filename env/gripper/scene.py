"""The gripper scene's MuJoCo model: the fixed scene from its MJCF plus one object set.

Objects differ per set, so the model is built per set with ``MjSpec`` (the fixed part is read
from ``assets/gripper_scene.xml``) and cached: a task switch to a set seen before costs no
compilation.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from env.gripper.objects import KitchenObject, Part, object_set

DATA_FILES = ("assets/gripper_scene.xml",)  # hashed into the code version of what imports this
SCENE_XML = Path(__file__).parent / DATA_FILES[0]
OBJECT_BODIES = ("object0", "object1")
BUTTON_BODIES = ("button0", "button1")  # 0 = red, 1 = blue
BUTTON_COLOURS = ("red", "blue")
EDGES = ("near", "far", "left", "right")
TABLE_INNER = (0.38, 0.28)  # |x|, |y| of the rims' inner faces in the MJCF (table top z = 0)
GEOM_TYPES = {
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
}


def _volume(part: Part) -> float:
    s = part.size
    if part.type == "cylinder":
        return math.pi * s[0] ** 2 * 2 * s[1]
    if part.type == "box":
        return 8 * s[0] * s[1] * s[2]
    if part.type == "sphere":
        return 4 / 3 * math.pi * s[0] ** 3
    length = float(np.linalg.norm(np.subtract(part.fromto[3:], part.fromto[:3])))
    return math.pi * s[0] ** 2 * length + 4 / 3 * math.pi * s[0] ** 3


def _add_object(spec: mujoco.MjSpec, body_name: str, obj: KitchenObject) -> None:
    body = spec.worldbody.add_body(name=body_name, pos=[0.0, 0.0, 0.0])
    body.add_freejoint(name=body_name)
    volumes = [_volume(p) for p in obj.parts]
    for i, (part, volume) in enumerate(zip(obj.parts, volumes, strict=True)):
        geom = body.add_geom(
            name=f"{body_name}_{i}",
            type=GEOM_TYPES[part.type],
            rgba=list(obj.rgba),
            friction=[obj.friction, 0.02, 0.002],
            mass=obj.mass * volume / sum(volumes),  # the object's mass, spread by volume
        )
        size = list(part.size) + [0.0] * (3 - len(part.size))
        geom.size = size
        if part.fromto is not None:
            geom.fromto = list(part.fromto)
        else:
            geom.pos = list(part.pos)


@lru_cache(maxsize=128)
def build_model(set_index: int) -> mujoco.MjModel:
    """The compiled scene with object set ``set_index``'s two objects as object0 / object1."""
    spec = mujoco.MjSpec.from_file(str(SCENE_XML))
    for body_name, obj in zip(OBJECT_BODIES, object_set(set_index).objects, strict=True):
        _add_object(spec, body_name, obj)
    return spec.compile()


class SceneIds:
    """Ids and address lookups the env needs every step, resolved once per model."""

    # geom owner codes, for reading contacts with one table lookup
    OTHER, GRIPPER, OBJECT0, OBJECT1, BUTTON0, BUTTON1 = range(6)
    EDGE0 = 6  # edges: EDGE0 + EDGES.index(edge)

    def __init__(self, model: mujoco.MjModel):
        body = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)  # noqa: E731
        geom = lambda name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)  # noqa: E731
        joint = lambda name: model.jnt_qposadr[  # noqa: E731
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        ]
        self.gripper_body = body("gripper")
        self.object_bodies = [body(name) for name in OBJECT_BODIES]
        self.button_bodies = [body(name) for name in BUTTON_BODIES]
        self.gripper_qpos = joint("gripper")
        self.object_qpos = [joint(name) for name in OBJECT_BODIES]
        self.finger_qpos = [joint("finger_left"), joint("finger_right")]
        self.target_mocap = model.body_mocapid[body("gripper_target")]
        self.panel_mocap = model.body_mocapid[body("panel")]
        self.button_mocaps = [model.body_mocapid[body(f"{b}_base")] for b in BUTTON_BODIES]
        owner = np.full(model.ngeom, self.OTHER, dtype=np.int64)
        gripper_bodies = {self.gripper_body, body("finger_left"), body("finger_right")}
        for g in range(model.ngeom):
            b = model.geom_bodyid[g]
            if b in gripper_bodies:
                owner[g] = self.GRIPPER
            elif b in self.object_bodies:
                owner[g] = self.OBJECT0 + self.object_bodies.index(b)
            elif b in self.button_bodies:
                owner[g] = self.BUTTON0 + self.button_bodies.index(b)
        for i, edge in enumerate(EDGES):
            owner[geom(f"edge_{edge}")] = self.EDGE0 + i
        self.geom_owner = owner
        # geom pair -> contact code (low owner * 16 + high owner), one lookup per contact
        low, high = np.minimum.outer(owner, owner), np.maximum.outer(owner, owner)
        self.pair_code = low * 16 + high
