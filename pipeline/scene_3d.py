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


def _box(rr, size, pos, quat, rgba):
    return rr.Boxes3D(
        half_sizes=[size],
        centers=[pos],
        quaternions=[_xyzw(quat)],
        colors=[rgba],
        fill_mode="solid",
    )


def _cylinder(rr, size, pos, quat, rgba):
    return rr.Cylinders3D(
        lengths=[2 * size[1]],
        radii=[size[0]],
        centers=[pos],
        quaternions=[_xyzw(quat)],
        colors=[rgba],
        fill_mode="solid",
    )


def _capsule(rr, size, pos, quat, rgba):
    # rerun's capsule starts at its translation; MuJoCo's is centred on its position
    axis = np.zeros(3)
    mujoco.mju_rotVecQuat(axis, np.array([0.0, 0.0, size[1]]), quat)
    return rr.Capsules3D(
        lengths=[2 * size[1]],
        radii=[size[0]],
        translations=[pos - axis],
        quaternions=[_xyzw(quat)],
        colors=[rgba],
    )


def _sphere(rr, size, pos, quat, rgba):
    return rr.Ellipsoids3D(
        half_sizes=[[size[0]] * 3], centers=[pos], colors=[rgba], fill_mode="solid"
    )


PRIMITIVES = {
    int(mujoco.mjtGeom.mjGEOM_BOX): _box,
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): _cylinder,
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): _capsule,
    int(mujoco.mjtGeom.mjGEOM_SPHERE): _sphere,
}


def log_geometry(rec, scene: Scene3D, prefix: str = "") -> None:
    """The geoms, static, each under its body's entity (in the body's frame), z up."""
    import rerun as rr

    model = scene.model
    rec.log(f"{prefix}{ROOT}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for body_geoms, name in zip(scene.geoms, scene.names, strict=True):
        for g in body_geoms:
            geom = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom_{g}"
            rgba = (np.clip(model.geom_rgba[g], 0, 1) * 255).astype(np.uint8)
            primitive = PRIMITIVES[int(model.geom_type[g])]
            rec.log(
                f"{prefix}{ROOT}/{name}/{geom}",
                primitive(rr, model.geom_size[g], model.geom_pos[g], model.geom_quat[g], rgba),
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


# a compact scene's entities: one per kind of primitive, each holding all geoms of that kind
KINDS = {
    int(mujoco.mjtGeom.mjGEOM_BOX): "boxes",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinders",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsules",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "spheres",
}


def send_compact(rec, scene: Scene3D, indexes: list, prefix: str = "") -> None:
    """The scene as a few entities (``scene_3d/boxes``, ``/cylinders``, ...), each holding
    every geom of its kind in world coordinates per step; sizes and colours static. For
    recordings of many episodes (the outcome matrix): rerun's viewer slows with the number of
    entities in the whole recording, and a body per entity made thousands."""
    import rerun as rr

    model, drawn = scene.model, scene.drawn
    rec.log(f"{prefix}{ROOT}", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for kind, name in KINDS.items():
        members = [i for i, g in enumerate(drawn) if int(model.geom_type[g]) == kind]
        if not members:
            continue
        ids = [drawn[i] for i in members]
        size = model.geom_size[ids]
        rgba = (np.clip(model.geom_rgba[ids], 0, 1) * 255).astype(np.uint8)
        steps, count = len(scene.geom_positions), len(members)
        centers = scene.geom_positions[:, members].reshape(-1, 3)
        wxyz = scene.geom_quaternions[:, members].reshape(-1, 4)
        if name == "boxes":
            static = rr.Boxes3D.from_fields(half_sizes=size, colors=rgba, fill_mode="solid")
            columns = rr.Boxes3D.columns(centers=centers, quaternions=_xyzw(wxyz))
        elif name == "cylinders":
            static = rr.Cylinders3D.from_fields(
                lengths=2 * size[:, 1], radii=size[:, 0], colors=rgba, fill_mode="solid"
            )
            columns = rr.Cylinders3D.columns(centers=centers, quaternions=_xyzw(wxyz))
        elif name == "capsules":  # rerun's capsule starts at its translation (see _capsule)
            static = rr.Capsules3D.from_fields(
                lengths=2 * size[:, 1], radii=size[:, 0], colors=rgba
            )
            half = np.tile(np.stack([np.zeros(count), np.zeros(count), size[:, 1]], 1), (steps, 1))
            axis = np.empty_like(half)
            for i in range(len(half)):
                mujoco.mju_rotVecQuat(axis[i], half[i], wxyz[i])
            columns = rr.Capsules3D.columns(translations=centers - axis, quaternions=_xyzw(wxyz))
        else:
            static = rr.Ellipsoids3D.from_fields(
                half_sizes=np.repeat(size[:, :1], 3, axis=1), colors=rgba, fill_mode="solid"
            )
            columns = rr.Ellipsoids3D.columns(centers=centers)
        entity = f"{prefix}{ROOT}/{name}"
        rec.log(entity, static, static=True)
        rec.send_columns(entity, indexes=indexes, columns=columns.partition([count] * steps))
