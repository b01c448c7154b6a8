"""Scripted demonstrator for the gripper suite, in the style of Meta-World's scripted policies.

Each call parses the observation into named parts, picks the current phase from what it sees
(a waypoint state machine without hidden state: the phase is re-read every step, so the
expert recovers from a slipped grasp), and moves toward the phase's waypoint with a
P-controller. It knows the task: which slot is the target in this episode's arrangement,
where to place, and the objects' shapes from the library.

Natural variation: every episode draws its own approach height, controller gain, lift
height, grasp offset and place point, so two demonstrations of one task differ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from env.gripper.env import WORKSPACE
from env.gripper.objects import KitchenObject, object_set
from env.gripper.observation import parse_state
from env.gripper.scene import TABLE_INNER
from env.gripper.tasks import GripperTask, Target
from env.observations import split_observation

OPEN, CLOSED = 1.0, 0.0
PUSH_HEIGHT = 0.015  # gripper height while pushing (fingertips 1 cm above the table)
PANEL_HALF = (0.1, 0.035)


def yaw_of(rotvec: np.ndarray) -> float:
    """Heading of the body's x axis for an axis-angle rotation (Rodrigues)."""
    angle = float(np.linalg.norm(rotvec))
    if angle < 1e-9:
        return 0.0
    k = rotvec / angle
    e1 = np.array([1.0, 0.0, 0.0])
    x_axis = (
        math.cos(angle) * e1 + math.sin(angle) * np.cross(k, e1) + (1 - math.cos(angle)) * k[0] * k
    )
    return math.atan2(x_axis[1], x_axis[0])


def nearest_turn(yaw: float, current: float) -> float:
    """A two-finger gripper is symmetric under a half turn: of yaw + k*pi, the one nearest
    ``current`` (so the gripper never spins round mid-task), kept within [-pi, pi]."""
    best = current + ((yaw - current + math.pi / 2) % math.pi - math.pi / 2)
    return best - math.copysign(math.pi, best) if abs(best) > math.pi else best


@dataclass
class Style:
    """One episode's demonstrator habits."""

    approach: float  # height above a waypoint before descending
    gain: float  # P gain toward the waypoint
    lift: float  # how high a grasped object's base is carried
    grasp_offset: np.ndarray  # xy offset of the grasp point
    place_shift: float  # where along the edge to place
    push_speed: float  # metres per step while pushing
    carry_speed: float  # metres per step (per axis) while carrying

    @classmethod
    def sample(cls, rng: np.random.Generator) -> Style:
        return cls(
            approach=float(rng.uniform(0.06, 0.1)),
            gain=float(rng.uniform(0.75, 1.0)),
            lift=float(rng.uniform(0.09, 0.13)),
            grasp_offset=rng.uniform(-0.004, 0.004, size=2),
            place_shift=float(rng.uniform(-0.03, 0.03)),
            push_speed=float(rng.uniform(0.024, 0.032)),
            carry_speed=float(rng.uniform(0.025, 0.035)),
        )


class GripperExpert:
    """``act(obs, task, style)`` for one env; ``batch_policy(tasks)`` for batched rollouts."""

    def __init__(self, seed: int | None = None):
        self.rng = np.random.default_rng(seed)

    def batch_policy(self, tasks: list[GripperTask], style_seeds: list[int] | None = None):
        """``act(obs, step)`` for a batch of envs running ``tasks``; each episode's habits
        from its own ``style_seeds`` entry (else drawn in turn from the expert's rng)."""
        if style_seeds is None:
            styles = [Style.sample(self.rng) for _ in tasks]
        else:
            styles = [Style.sample(np.random.default_rng(s)) for s in style_seeds]
        tasks = [GripperTask.from_any(t) for t in tasks]

        def act(obs: np.ndarray | dict, _step: int) -> np.ndarray:
            obs, _ = split_observation(obs)  # image observations carry the state beside
            return np.stack([self.act(o, t, s) for o, t, s in zip(obs, tasks, styles, strict=True)])

        return act

    def act(self, obs: np.ndarray, task: GripperTask, style: Style) -> np.ndarray:
        parts = parse_state(np.asarray(obs, dtype=np.float64))
        target = task.target()
        objects = object_set(task.object_set).objects
        if task.family == "button":
            pos, yaw, fingers = self._press(parts, target.slot, style)
        elif task.family == "slide":
            pos, yaw, fingers = self._push(parts, target.slot, objects, style)
        else:
            pos, yaw, fingers = self._grasp_and_move(parts, task.family, target, objects, style)
        hand = parts["hand"]
        command = hand + style.gain * (pos - hand)
        command = np.clip(command, WORKSPACE[0], WORKSPACE[1])
        return np.concatenate([command, [0.0, 0.0, yaw], [fingers]])

    # -- families --------------------------------------------------------------------------
    def _press(self, parts, slot: int, style: Style):
        hand, button = parts["hand"], parts["buttons"][slot]
        # fingers closed, turned so they line up along the panel: only this button is hit
        yaw = 0.0
        if np.linalg.norm(hand[:2] - button[:2]) > 0.01:
            return np.array([*button[:2], button[2] + style.approach]), yaw, CLOSED
        return np.array([*button[:2], button[2] - 0.012]), yaw, CLOSED

    def _push(self, parts, slot: int, objects: tuple[KitchenObject, ...], style: Style):
        """Push object ``slot`` into the other with the closed fingers, from behind."""
        hand = parts["hand"]
        a, b = parts["objects"][slot], parts["objects"][1 - slot]
        offset = b[:2] - a[:2]
        direction = offset / max(np.linalg.norm(offset), 1e-6)
        radius = objects[slot].radius
        behind = a[:2] - direction * (radius + 0.025)
        # the closed fingers' wide face (local y) toward B
        heading = math.atan2(direction[1], direction[0]) - math.pi / 2
        yaw = nearest_turn(heading, float(parts["hand_rot"][2]))
        rel = hand[:2] - a[:2]
        along = rel @ direction
        off_line = rel - along * direction
        lined_up = np.linalg.norm(off_line) < 0.02 and -(radius + 0.05) < along < 0
        if lined_up and hand[2] < PUSH_HEIGHT + 0.03:
            # slowly (a shove sends A flying), steering back onto the line from A to B
            goal = hand[:2] + style.push_speed * direction - 0.5 * off_line
            return np.array([*goal, PUSH_HEIGHT]), yaw, CLOSED
        travel = max(PUSH_HEIGHT + style.approach, max(o.height for o in objects) + 0.03)
        if np.linalg.norm(hand[:2] - behind) > 0.015:
            if hand[2] < travel - 0.02 and np.linalg.norm(hand[:2] - behind) > 0.05:
                return np.array([*hand[:2], travel]), yaw, CLOSED  # rise before travelling
            return np.array([*behind, travel]), yaw, CLOSED
        return np.array([*behind, PUSH_HEIGHT]), yaw, CLOSED

    def _grasp_and_move(self, parts, family: str, target: Target, objects, style: Style):
        slot = target.slot
        hand, fingers = parts["hand"], parts["fingers"]
        obj, spec = parts["objects"][slot], objects[slot]
        height = spec.grasp_height
        grasp_point = np.array([*(obj[:2] + style.grasp_offset), obj[2] + height])
        grasp_point[2] = max(grasp_point[2], WORKSPACE[0][2])
        closed_on_it = fingers * 0.06 < (spec.grasp_width - 0.012) / 2 + 0.008
        in_hand = np.linalg.norm(hand - (obj + [0, 0, height])) < 0.04
        yaw = nearest_turn(yaw_of(parts["object_rots"][slot]), float(parts["hand_rot"][2]))
        if closed_on_it and in_hand:
            yaw = float(parts["hand_rot"][2])  # hold the grasp's heading
            if family == "grasp":
                return np.array([*hand[:2], grasp_point[2] + style.lift]), yaw, CLOSED
            return self._carry(parts, slot, target.edge, spec, objects, style), yaw, CLOSED
        if not closed_on_it and fingers < 0.9 and np.linalg.norm(hand - grasp_point) > 0.02:
            # a failed grasp: open and lift before trying again
            return np.array([*hand[:2], grasp_point[2] + style.approach]), yaw, OPEN
        if np.linalg.norm(hand[:2] - grasp_point[:2]) > 0.012:
            clear = max(grasp_point[2] + style.approach, obj[2] + spec.height + 0.02)
            above = np.array([*grasp_point[:2], clear])
            if hand[2] < clear - 0.03:
                above[:2] = hand[:2] + np.clip(above[:2] - hand[:2], -0.01, 0.01)
            return above, yaw, OPEN
        if hand[2] > grasp_point[2] + 0.008:
            return grasp_point, yaw, OPEN
        return grasp_point, yaw, CLOSED

    def _carry(self, parts, slot: int, edge: str, spec: KitchenObject, objects, style: Style):
        """Carry the grasped object over the edge's place point, then lower it against the rim."""
        hand, obj = parts["hand"], parts["objects"][slot]
        other, other_spec = parts["objects"][1 - slot], objects[1 - slot]
        place = self._place_point(obj, other, other_spec, parts["buttons"], edge, spec, style)
        hold = hand - obj  # where the object hangs from the gripper
        carry_base = max(style.lift, other_spec.height + 0.04)
        if obj[2] < 0.04 and np.linalg.norm(obj[:2] - place) > 0.05:
            return np.array([*hand[:2], obj[2] + hold[2] + carry_base])  # lift first
        outward = self._outward(edge)
        beyond = (obj[:2] - place) @ outward  # how far past the place point, toward the rim
        if np.linalg.norm(obj[:2] - place) > 0.015 and not (0 < beyond < 0.1 and obj[2] < 0.02):
            # at a walking pace: a fast swing shakes the object out of the fingers
            step = np.clip(place + hold[:2] - hand[:2], -style.carry_speed, style.carry_speed)
            return np.array([*(hand[:2] + step), carry_base + hold[2]])
        if obj[2] > 0.012:  # lower it next to the rim
            return np.array([*(place + hold[:2]), 0.006 + hold[2]])
        return np.array([*(hand[:2] + 0.02 * outward), 0.006 + hold[2]])  # slide it to the rim

    @staticmethod
    def _outward(edge: str) -> np.ndarray:
        normals = {"near": (0.0, -1.0), "far": (0.0, 1.0), "left": (-1.0, 0.0), "right": (1.0, 0.0)}
        return np.array(normals[edge])

    @staticmethod
    def _place_point(obj, other, other_spec, buttons, edge: str, spec, style: Style):
        ix, iy = TABLE_INNER
        reach = spec.radius + 0.01  # set it down just inside the rim, then slide it there
        if edge in ("near", "far"):
            side_room = ix - spec.radius - 0.025  # keep off the side rims
            x = float(np.clip(obj[0] + style.place_shift, -side_room, side_room))
            y = -iy + reach if edge == "near" else iy - reach
            if edge == "far":  # keep clear of the button panel at the back
                panel_x = float(buttons[:, 0].mean())
                clear = PANEL_HALF[0] + spec.radius + 0.01
                if abs(x - panel_x) < clear:
                    x = panel_x + math.copysign(clear, x - panel_x if x != panel_x else 1.0)
                    if abs(x) > side_room:
                        x = panel_x - math.copysign(clear, x - panel_x)
            return np.array([x, y])
        x = -ix + reach if edge == "left" else ix - reach
        candidates = np.linspace(-0.18, 0.04, 12)  # clear of the near rim and the panel
        gap = np.hypot(x - other[0], candidates - other[1]) - other_spec.radius - spec.radius
        cost = np.abs(candidates - obj[1]) - 10 * np.minimum(gap - 0.03, 0)
        return np.array([x, candidates[int(np.argmin(cost))] + 0.3 * style.place_shift])
