"""A MuJoCo scene in rerun: every body that carries geometry as an entity with a pose per step
(``rr.Transform3D``) and its geoms, in the body's frame, as rerun primitives logged once.

A suite with a 3-D scene names, in ``SCENES``, a function from a task's facts to its MuJoCo
model and a setter that poses the model from one stored state (kinematics only, nothing is
simulated), so a state-space dataset is drawn in 3-D from its rows alone.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

SCENES = {"gripper": "env.gripper.pose:scene_of_task"}  # suite name -> facts -> (model, setter)
ROOT = "scene_3d"


@dataclass
class Scene3D:
    model: mujoco.MjModel
    bodies: list[int]  # ids of the bodies drawn
    geoms: list[list[int]]  # each drawn body's geoms that have a rerun primitive
    names: list[str]  # their entity names
    positions: np.ndarray  # (T, B, 3) world positions per step
    quaternions: np.ndarray  # (T, B, 4) world orientations per step, (w, x, y, z)
    geom_positions: np.ndarray  # (T, G, 3) every drawn geom's world position per step
    geom_quaternions: np.ndarray  # (T, G, 4) and orientation (w, x, y, z), geoms in order

    @property
    def drawn(self) -> list[int]:
        """The drawn geoms, body after body: the order of the geom_* arrays."""
        return [g for body_geoms in self.geoms for g in body_geoms]


def scene_for(suite_name: str, facts: dict, states: np.ndarray) -> Scene3D | None:
    """The 3-D scene of one episode's ``states``; None for a suite without one."""
    if suite_name not in SCENES:
        return None
    module, function = SCENES[suite_name].split(":")
    model, set_state = getattr(importlib.import_module(module), function)(facts)
    return poses(model, set_state, states)


def poses(
    model: mujoco.MjModel,
    set_state: Callable[[mujoco.MjData, np.ndarray], None],
    states: np.ndarray,
) -> Scene3D:
    data = mujoco.MjData(model)
    geoms = [_drawn_geoms(model, b) for b in range(model.nbody)]
    bodies = [b for b in range(model.nbody) if geoms[b]]
    drawn = [g for b in bodies for g in geoms[b]]
    positions = np.empty((len(states), len(bodies), 3))
    quaternions = np.empty((len(states), len(bodies), 4))
    geom_positions = np.empty((len(states), len(drawn), 3))
    geom_quaternions = np.empty((len(states), len(drawn), 4))
    for t, state in enumerate(states):
        set_state(data, state)
        positions[t], quaternions[t] = data.xpos[bodies], data.xquat[bodies]
        geom_positions[t] = data.geom_xpos[drawn]
        for i, g in enumerate(drawn):
            mujoco.mju_mat2Quat(geom_quaternions[t, i], data.geom_xmat[g])
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body_{b}" for b in bodies]
    return Scene3D(
        model,
        bodies,
        [geoms[b] for b in bodies],
        names,
        positions,
        quaternions,
        geom_positions,
        geom_quaternions,
    )


def _drawn_geoms(model: mujoco.MjModel, body: int) -> list[int]:
    """A body's geoms that have a rerun primitive (planes, such as a floor, are left out)."""
    return [
        g
        for g in range(model.ngeom)
        if model.geom_bodyid[g] == body and int(model.geom_type[g]) in PRIMITIVES
    ]


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.asarray(wxyz)[..., [1, 2, 3, 0]]


# One builder per MuJoCo primitive, for N geoms of its kind: sizes (N, 3) as MuJoCo's
# geom_size; positions (..., N, 3) and orientations (..., N, 4) as (w, x, y, z), with any
# leading (step) dimensions. Each returns the rerun archetype, its shape fields (N
# instances) and its pose fields (flattened: N instances per leading index).
def _flat(pos, wxyz) -> tuple[np.ndarray, np.ndarray]:
    return np.reshape(pos, (-1, 3)), _xyzw(np.reshape(wxyz, (-1, 4)))


def _box(rr, size, pos, wxyz):
    centers, xyzw = _flat(pos, wxyz)
    return (
        rr.Boxes3D,
        {"half_sizes": size, "fill_mode": "solid"},
        {"centers": centers, "quaternions": xyzw},
    )


def _cylinder(rr, size, pos, wxyz):
    centers, xyzw = _flat(pos, wxyz)
    return (
        rr.Cylinders3D,
        {"lengths": 2 * size[:, 1], "radii": size[:, 0], "fill_mode": "solid"},
        {"centers": centers, "quaternions": xyzw},
    )


def _capsule(rr, size, pos, wxyz):
    # rerun's capsule starts at its translation; MuJoCo's is centred on its position
    half = np.zeros(np.shape(pos))
    half[..., 2] = size[:, 1]
    half, quats = half.reshape(-1, 3), np.reshape(wxyz, (-1, 4))
    axis = np.empty_like(half)
    for i in range(len(half)):
        mujoco.mju_rotVecQuat(axis[i], half[i], quats[i])
    centers, xyzw = _flat(pos, wxyz)
    return (
        rr.Capsules3D,
        {"lengths": 2 * size[:, 1], "radii": size[:, 0]},
        {"translations": centers - axis, "quaternions": xyzw},
    )


def _sphere(rr, size, pos, wxyz):
    centers, _ = _flat(pos, wxyz)
    return (
        rr.Ellipsoids3D,
        {"half_sizes": np.repeat(size[:, :1], 3, axis=1), "fill_mode": "solid"},
        {"centers": centers},
    )


# MuJoCo geom type -> (the compact scene's entity name, builder)
PRIMITIVES = {
    int(mujoco.mjtGeom.mjGEOM_BOX): ("boxes", _box),
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): ("cylinders", _cylinder),
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): ("capsules", _capsule),
    int(mujoco.mjtGeom.mjGEOM_SPHERE): ("spheres", _sphere),
}


def _rgba(model: mujoco.MjModel, geoms) -> np.ndarray:
    return (np.clip(model.geom_rgba[geoms], 0, 1) * 255).astype(np.uint8)


def log_geometry(rec, scene: Scene3D, prefix: str = "") -> None:
    """The geoms, static, each under its body's entity (in the body's frame), z up."""
    import rerun as rr

    model = scene.model
    rec.log(f"{prefix}{ROOT}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for body_geoms, name in zip(scene.geoms, scene.names, strict=True):
        for g in body_geoms:
            geom = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom_{g}"
            _, build = PRIMITIVES[int(model.geom_type[g])]
            archetype, shape, pose = build(
                rr, model.geom_size[[g]], model.geom_pos[[g]], model.geom_quat[[g]]
            )
            rec.log(
                f"{prefix}{ROOT}/{name}/{geom}",
                archetype(**shape, **pose, colors=_rgba(model, [g])),
                static=True,
            )


def send_poses(rec, scene: Scene3D, indexes: list, prefix: str = "") -> None:
    """Every drawn body's world pose at each step of ``indexes`` (its geoms follow), a
    column per body."""
    import rerun as rr

    for b, name in enumerate(scene.names):
        rec.send_columns(
            f"{prefix}{ROOT}/{name}",
            indexes=indexes,
            columns=rr.Transform3D.columns(
                translation=scene.positions[:, b],
                quaternion=_xyzw(scene.quaternions[:, b]),
            ),
        )


def send_compact(rec, scene: Scene3D, indexes: list, prefix: str = "") -> None:
    """The scene as a few entities (``scene_3d/boxes``, ``/cylinders``, ...), each holding
    every geom of its kind in world coordinates per step; sizes and colours static. For
    recordings of many episodes (the outcome matrix): rerun's viewer slows with the number of
    entities in the whole recording, and a body per entity made thousands."""
    import rerun as rr

    model, drawn = scene.model, scene.drawn
    steps = len(scene.geom_positions)
    rec.log(f"{prefix}{ROOT}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for kind, (name, build) in PRIMITIVES.items():
        members = [i for i, g in enumerate(drawn) if int(model.geom_type[g]) == kind]
        if not members:
            continue
        ids = [drawn[i] for i in members]
        archetype, shape, pose = build(
            rr,
            model.geom_size[ids],
            scene.geom_positions[:, members],
            scene.geom_quaternions[:, members],
        )
        entity = f"{prefix}{ROOT}/{name}"
        rec.log(entity, archetype.from_fields(**shape, colors=_rgba(model, ids)), static=True)
        columns = archetype.columns(**pose).partition([len(ids)] * steps)
        rec.send_columns(entity, indexes=indexes, columns=columns)
