"""The gripper suite: library, tasks, swaps, success checks, failure classifier, expert."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from env.gripper import outcomes
from env.gripper.env import GripperEnv
from env.gripper.expert import GripperExpert, Style
from env.gripper.layout import original_layout, swapped_layout
from env.gripper.objects import MAX_GRASP_WIDTH, object_library, object_sets
from env.gripper.tasks import FAMILIES, GripperTask, Target, task_suite

SUITE = [t for _, t in task_suite()]


def first_task(family: str, task_type: int, **changes) -> GripperTask:
    task = next(t for t in SUITE if t.family == family and t.task_type == task_type)
    return replace(task, **changes)


def run_expert(env: GripperEnv, task: GripperTask, acting_as: GripperTask, seed: int = 0):
    """Run the expert for ``acting_as`` in an env whose real task is ``task``."""
    obs, _ = env.reset(seed=seed, options={"task": task})
    expert, style = GripperExpert(), Style.sample(np.random.default_rng(seed))
    info = {}
    for _ in range(50):
        obs, reward, terminated, _, info = env.step(expert.act(obs, acting_as, style))
        if terminated:
            assert reward == 1.0
            break
    return info["is_success"], outcomes.classify(task.family, task.target(), info["episode_facts"])


def test_library_is_deterministic_named_and_graspable():
    library = object_library()
    assert len(library) >= 96
    assert len({o.name for o in library}) == len(library)
    assert object_library(7) != library and object_library.__wrapped__(20191001) == library
    assert all(o.grasp_width <= MAX_GRASP_WIDTH for o in library)
    assert len({o.kind for o in library}) >= 10
    assert len({o.mass for o in library}) > 50 and len({o.friction for o in library}) > 50


def test_object_sets_hold_out_unseen_objects():
    sets = object_sets()
    assert len(sets) == 96
    by_split = {
        s: [o for o in sets if o.split == s] for s in ("meta_train", "meta_val", "meta_test")
    }
    assert [len(v) for v in by_split.values()] == [86, 5, 5]
    train_objects = {n for s in by_split["meta_train"] for n in s.names}
    held_out = {n for k in ("meta_val", "meta_test") for s in by_split[k] for n in s.names}
    assert not train_objects & held_out
    assert len({frozenset(s.names) for s in sets}) == 96


def test_task_suite_is_the_papers_768_tasks():
    tasks = task_suite()
    assert len(tasks) == 768
    counts = {
        s: sum(split == s for split, _ in tasks) for s in ("meta_train", "meta_val", "meta_test")
    }
    assert counts == {"meta_train": 688, "meta_val": 40, "meta_test": 40}
    kinds = {(t.family, t.task_type) for _, t in tasks}
    assert len(kinds) == 8
    assert task_suite(0) == tasks and task_suite(1) != tasks
    # extra meta-train tasks come after the paper's, which stay put, and demonstrate both slots
    more = task_suite(0, extra_train_tasks=1)
    assert more[:768] == tasks and len(more) == 768 + 688
    assert all(split == "meta_train" for split, _ in more[768:])
    for (_, paper), (_, extra) in zip(
        [t for t in tasks if t[0] == "meta_train"], more[768:], strict=True
    ):
        assert (extra.family, extra.task_type, extra.object_set) == (
            paper.family,
            paper.task_type,
            paper.object_set,
        )
        assert extra.demo_slot != paper.demo_slot and extra.layout_seed != paper.layout_seed


def test_bad_task_is_refused_by_field():
    with pytest.raises(ValueError, match="family"):
        GripperTask("juggle", 1, 0, 0, 1)
    with pytest.raises(ValueError, match="edge"):
        GripperTask("pick_place", 1, 0, 0, 1, edge="left")  # type 1 places near / far
    with pytest.raises(ValueError, match="missing"):
        GripperTask.from_any({"family": "grasp"})


@pytest.mark.parametrize("family", FAMILIES)
def test_types_follow_side_or_identity(family):
    side = first_task(family, 1, demo_slot=0)
    same = first_task(family, 2, demo_slot=0)
    assert side.in_arrangement("original").target().slot == 0
    assert same.in_arrangement("swapped").target().slot == 0
    expected = 0 if family == "pick_place" else 1  # pick and place is by identity in both
    assert side.in_arrangement("swapped").target().slot == expected


def test_swap_moves_objects_across_and_swaps_buttons():
    original = original_layout(123)
    swapped = swapped_layout(original, np.random.default_rng(0))
    assert original.object_sides[0] != original.object_sides[1]
    assert swapped.object_sides == tuple(1 - s for s in original.object_sides)
    np.testing.assert_allclose(swapped.button_xy, original.button_xy[::-1])
    np.testing.assert_allclose(swapped.panel_xy, original.panel_xy)
    # and in the env: the observation shows it
    env = GripperEnv()
    task = first_task("grasp", 1)
    obs_o, info_o = env.reset(seed=0, options={"task": task.in_arrangement("original")})
    obs_s, _ = env.reset(seed=0, options={"task": task.in_arrangement("swapped")})
    assert np.all(np.sign(obs_o[[7, 13]]) == -np.sign(obs_s[[7, 13]]))
    np.testing.assert_allclose(obs_o[19:21], obs_s[22:24], atol=1e-6)  # red <-> blue
    np.testing.assert_allclose(info_o["layout"]["object_xy"], obs_o[[[7, 8], [13, 14]]], atol=1e-3)


def test_check_env_and_seed_determinism():
    env = GripperEnv(task=first_task("slide", 2))
    check_env(env, skip_render_check=True)
    a, b = GripperEnv(), GripperEnv()
    task = first_task("pick_place", 2)
    trajectories = []
    for e in (a, b):
        obs, _ = e.reset(seed=5, options={"task": task})
        expert, style = GripperExpert(), Style.sample(np.random.default_rng(1))
        states = [obs]
        for _ in range(15):
            obs, *_ = e.step(expert.act(obs, task, style))
            states.append(obs)
        trajectories.append(np.array(states))
    np.testing.assert_array_equal(trajectories[0], trajectories[1])
    obs_other, _ = a.reset(seed=6, options={"task": task})
    assert not np.allclose(obs_other, trajectories[0][0])  # a new seed, a new gripper start


def test_gym_make_and_pixel_observations():
    import env as _registers_wtl_envs  # noqa: F401

    env = gym.make("wtl/Gripper-v0", obs_type="pixels_agent_pos")
    obs, _ = env.reset(seed=0, options={"task": first_task("button", 1)})
    assert obs["pixels"].shape == (220, 300, 3) and obs["pixels"].dtype == np.uint8
    assert obs["pixels"].std() > 10  # a rendered scene, not a blank frame
    np.testing.assert_allclose(obs["agent_pos"], obs["environment_state"][:7])
    assert env.observation_space.contains(obs)
    env.close()


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("task_type", [1, 2])
def test_expert_succeeds_and_wrong_behaviour_fails(family, task_type):
    env = GripperEnv()
    task = first_task(family, task_type)
    for arrangement in ("original", "swapped"):
        real = task.in_arrangement(arrangement)
        success, outcome = run_expert(env, real, real)
        assert success and outcome == "success", (arrangement, outcome)
    # acting on the other object / button (for side types in the swapped scene: doing what the
    # demo did, the other type's reading of the demo) does the task on the wrong target
    real = task.in_arrangement("swapped")
    wrong = replace(real, demo_slot=1 - real.demo_slot)
    success, outcome = run_expert(env, real, wrong)
    assert not success and outcome == "wrong_object"


def test_pick_place_on_the_wrong_edge_is_wrong_place():
    env = GripperEnv()
    task = first_task("pick_place", 2, edge="left").in_arrangement("swapped")
    success, outcome = run_expert(env, task, replace(task, edge="right"))
    assert not success and outcome == "wrong_object"


# -- success and classifier on constructed states ------------------------------------------
def facts_with(**values) -> np.ndarray:
    facts = outcomes.new_facts()
    facts[outcomes.REACH_OBJECT] = facts[outcomes.REACH_BUTTON] = 0.3  # far from everything
    for name, value in values.items():
        facts[outcomes.FACT_NAMES.index(name)] = value
    return facts


@pytest.mark.parametrize(
    ("family", "target", "facts", "expected"),
    [
        ("button", Target(0), facts_with(pressed_0=1), "success"),
        ("button", Target(0), facts_with(pressed_1=1), "wrong_object"),
        ("button", Target(0), facts_with(reach_button_1=0.03), "wrong_object"),
        ("button", Target(0), facts_with(reach_button_0=0.02), "missed_object"),
        ("grasp", Target(1), facts_with(lifted_1=0.06), "success"),
        ("grasp", Target(1), facts_with(lifted_1=0.04), "missed_object"),  # under threshold
        ("grasp", Target(1), facts_with(lifted_0=0.08), "wrong_object"),
        ("slide", Target(0), facts_with(slid_0=1), "success"),
        ("slide", Target(0), facts_with(slid_1=1), "wrong_object"),
        ("pick_place", Target(0, "far"), facts_with(placed_0_far=1), "success"),
        ("pick_place", Target(0, "far"), facts_with(placed_0_near=1), "wrong_object"),
        ("pick_place", Target(0, "far"), facts_with(placed_1_far=1), "wrong_object"),
        ("pick_place", Target(0, "far"), facts_with(lifted_0=0.1), "missed_object"),
    ],
)
def test_classifier_on_constructed_facts(family, target, facts, expected):
    assert outcomes.classify(family, target, facts) == expected
    assert outcomes.is_success(family, target, facts) == (expected == "success")


def _hold_still(env: GripperEnv) -> np.ndarray:
    """An action that keeps the gripper where its mocap target is, fingers open."""
    return np.concatenate([env.data.mocap_pos[env.ids.target_mocap], [0, 0, 0], [1.0]])


def test_env_success_on_constructed_states():
    env = GripperEnv()
    # grasping: the right object in the air succeeds on the next step, the other does not
    task = first_task("grasp", 2).in_arrangement("swapped")
    for slot, expected in ((task.target().slot, True), (task.target().other, False)):
        env.reset(seed=0, options={"task": task})
        env.data.qpos[env.ids.object_qpos[slot] + 2] = 0.2
        mujoco.mj_forward(env.model, env.data)
        *_, terminated, _, info = env.step(_hold_still(env))
        assert terminated == expected == info["is_success"]
    # sliding: A moved into B
    task = first_task("slide", 2).in_arrangement("swapped")
    env.reset(seed=0, options={"task": task})
    a, b = task.target().slot, task.target().other
    qa, qb = env.ids.object_qpos[a], env.ids.object_qpos[b]
    half_widths = [o.grasp_width / 2 for o in env._objects]  # body radius (no handle)
    gap = half_widths[a] + half_widths[b] - 0.002  # just touching
    env.data.qpos[qa : qa + 2] = env.data.qpos[qb : qb + 2] + [gap, 0]
    mujoco.mj_forward(env.model, env.data)
    *_, terminated, _, info = env.step(_hold_still(env))
    assert terminated and info["is_success"]
    # button: the gripper pressed onto the right button
    task = first_task("button", 2).in_arrangement("swapped")
    env.reset(seed=0, options={"task": task})
    button = env.data.xpos[env.ids.button_bodies[task.target().slot]]
    target_pose = np.concatenate([button[:2], [button[2] + 0.05], [0, 0, 0], [0.0]])
    for _ in range(6):
        *_, terminated, _, info = env.step(target_pose)
        target_pose[2] = button[2] - 0.01
        if terminated:
            break
    assert terminated and info["is_success"]


def test_crop_and_resize_centre_and_random():
    import torch

    from env.gripper.camera import crop_and_resize

    frames = torch.zeros(2, 3, 220, 300, dtype=torch.uint8)
    frames[:, :, 10:210, 10:290] = 255  # exactly the centre 200x280 crop is white
    out = crop_and_resize(frames)
    assert out.shape == (2, 3, 100, 100) and out.dtype == torch.float32
    assert torch.allclose(out, torch.ones_like(out))  # the centre crop sees only white
    generator = torch.Generator().manual_seed(0)
    shifted = crop_and_resize(frames.repeat(8, 1, 1, 1), generator)
    assert (shifted < 1).any()  # random crops reach the black border
    assert len({round(float(m), 4) for m in shifted.mean(dim=(1, 2, 3))}) > 1  # one crop each
    with pytest.raises(ValueError, match="220, 300"):
        crop_and_resize(torch.zeros(1, 3, 100, 100))


@pytest.mark.parametrize("n", [1, 3])
@pytest.mark.parametrize("rendered", [False, True])
def test_centre_crop_is_the_random_crops_gather_at_the_centre(n, rendered):
    """The evaluation path slices; the training path gathers per-frame offsets: at the
    centre offsets both give the same floats, bit for bit, from uint8 and float frames, in
    the same (channels-last) layout, for one frame too. The layout matters: the encoder's
    conv rounds differently on the two, and a closed-loop trial turns that into other
    episodes (what a single-frame NCHW slice did in the env's loop)."""
    import torch
    import torch.nn.functional as F

    from env.gripper.camera import POLICY_SIZE, crop_and_resize, crops_at

    frames = torch.randint(0, 256, (n, 3, 220, 300), generator=torch.Generator().manual_seed(0))
    frames = frames.to(torch.uint8)
    if rendered:  # as the env renders them: (n, H, W, 3), seen channels-first
        frames = frames.permute(0, 2, 3, 1).contiguous().permute(0, 3, 1, 2)
    centre = torch.full((n,), 10)
    gathered = crops_at(frames, centre, centre).float() / 255.0
    expected = F.interpolate(
        gathered, size=POLICY_SIZE, mode="bilinear", antialias=True, align_corners=False
    )
    for given in (frames, frames.float() / 255.0):
        out = crop_and_resize(given)
        assert torch.equal(out, expected)
        assert out.is_contiguous(memory_format=torch.channels_last)
        assert expected.is_contiguous(memory_format=torch.channels_last)
