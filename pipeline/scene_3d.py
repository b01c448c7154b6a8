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
    positions = np.empty((len(states), len(bodies), 3))
    quaternions = np.empty((len(states), len(bodies), 4))
    for t, state in enumerate(states):
        set_state(data, state)
        positions[t], quaternions[t] = data.xpos[bodies], data.xquat[bodies]
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body_{b}" for b in bodies]
    return Scene3D(model, bodies, [geoms[b] for b in bodies], names, positions, quaternions)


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
