"""The gripper demonstrations stage: paper protocol, stock LeRobot loading, determinism."""

from __future__ import annotations

import copy
import json
import os
import shutil

import numpy as np
import pytest
import torch
from conftest import ROOT, smoke_outputs

from env.gripper.outcomes import OUTCOMES
from env.gripper.tasks import FAMILIES
from pipeline import demos
from pipeline.config import load_config
from pipeline.episode_bank import load_episode_bank
from pipeline.lerobot_io import read_columns
from pipeline.runner import run
from pipeline.seeds import stream_rng, stream_seed
from pipeline.suites.gripper import SUITE
from pipeline.tasks import SPLITS, TaskRecord, read_tasks, split_ranges


@pytest.fixture(scope="module")
def gripper_demos(tmp_path_factory):
    out = smoke_outputs(tmp_path_factory)
    config = load_config(ROOT / "stages.yaml", "smoke")
    paths = run(config, out, ["gripper_demos"], quiet=True, log=lambda *_: None)
    return config, out, paths["gripper_demos"]


def test_paper_protocol_and_task_table(gripper_demos):
    config, _, root = gripper_demos
    params = config.stages["gripper_demos"].params
    n_sets = params["train_sets"] + params["val_sets"] + params["test_sets"]
    header, tasks = read_tasks(root)
    extra = 8 * params["train_sets"] * params["extra_train_tasks"]  # meta-train only
    assert header["env_id"] == "wtl/Gripper-v0" and len(tasks) == 8 * n_sets + extra
    assert sum(t.split == "meta_train" for t in tasks) == 8 * params["train_sets"] + extra
    assert {t.split for t in tasks} == {"meta_train", "meta_val", "meta_test"}
    assert {(t.facts["family"], t.facts["task_type"]) for t in tasks} == {
        (f, k) for f in FAMILIES for k in (1, 2)
    }
    assert all(len(t.facts["objects"]) == 2 and "layout_seed" in t.facts for t in tasks)
    columns = read_columns(
        root,
        [
            "episode_index",
            "episode_in_task",
            "arrangement",
            "next.success",
            "outcome",
            "object_set",
            "task_id",
        ],  # fmt: skip
    )
    first = np.r_[True, np.diff(columns["episode_index"]) != 0]
    # demo 0 in the original layout, demo 1 in the swapped one
    np.testing.assert_array_equal(columns["arrangement"][first], columns["episode_in_task"][first])
    ends = np.r_[first[1:], True]
    assert columns["next.success"][ends].all()  # failed demos are re-recorded
    labels = columns["outcome"][ends]
    np.testing.assert_array_equal(
        labels == OUTCOMES.index("success"), columns["next.success"][ends]
    )
    by_task = {t.task_id: t for t in tasks}
    assert all(
        by_task[int(i)].facts["object_set"] == int(s)
        for i, s in zip(columns["task_id"][first], columns["object_set"][first], strict=True)
    )


def test_info_splits_hold_only_their_episodes(gripper_demos):
    """The extra meta-train tasks come after the held-out ones in the task table; a reader
    taking info.json's meta_train range must still get meta-train episodes only."""
    _, _, root = gripper_demos
    splits = json.loads((root / "meta" / "info.json").read_text())["splits"]
    columns = read_columns(root, ["episode_index", "split"])
    first = np.r_[True, np.diff(columns["episode_index"]) != 0]
    split_of_episode = columns["split"][first]
    _, tasks = read_tasks(root)
    assert max(t.task_id for t in tasks if t.split == "meta_train") > min(
        t.task_id for t in tasks if t.split != "meta_train"
    )  # the case this guards: meta-train task ids after held-out ones
    covered = 0
    for index, split in enumerate(SPLITS):
        start, end = map(int, splits[split].split(":"))
        assert (split_of_episode[start:end] == index).all(), split
        covered += end - start
    assert covered == len(split_of_episode)


def test_split_ranges_refuses_a_split_in_pieces():
    def record(task_id, split, episodes):
        return TaskRecord(task_id, split, {}, "", episodes)

    ordered = [record(0, "meta_train", [0, 1]), record(1, "meta_val", [2, 3])]
    assert split_ranges(ordered) == {"train": "0:4", "meta_train": "0:2", "meta_val": "2:4"}
    interleaved = [*ordered, record(2, "meta_train", [4, 5])]
    with pytest.raises(ValueError, match="meta_train: its 4 episodes are not one range"):
        split_ranges(interleaved)


def test_loads_in_stock_lerobot(gripper_demos):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    _, _, root = gripper_demos
    dataset = LeRobotDataset("wtl/gripper_demos", root=root)
    _, tasks = read_tasks(root)
    assert dataset.num_episodes == 2 * len(tasks)
    batch = next(iter(torch.utils.data.DataLoader(dataset, batch_size=8, shuffle=True)))
    assert batch["observation.state"].shape == (8, 25) and batch["action"].shape == (8, 7)
    assert batch["episode_facts"].shape == (8, 18)
    assert "gripper task" in batch["task"][0]
    info = json.loads((root / "meta" / "info.json").read_text())
    assert info["fps"] == 10 and info["robot_type"] == "wtl_floating_gripper_7dof"
    assert info["features"]["observation.state"]["names"][7] == "object0_x"


def test_deterministic_from_the_seed(gripper_demos, tmp_path):
    config, _, root = gripper_demos
    again = run(config, tmp_path, ["gripper_demos"], quiet=True, log=lambda *_: None)
    assert again["gripper_demos"].name == root.name
    keys = ["observation.state", "action", "episode_facts"]
    a, b = read_columns(root, keys), read_columns(again["gripper_demos"], keys)
    for key in keys:
        np.testing.assert_array_equal(a[key], b[key])
    shutil.rmtree(tmp_path)


@pytest.mark.xdist_group("camera")  # beside the keypoint tests, on the same demos
def test_images_preset_writes_scene_video(camera_demos):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    _, _, root, scheduling = camera_demos
    assert list((root / "videos" / "observation.images.scene").glob("chunk-*/file-*.mp4"))
    # recorded in pieces (two processes): the AV1 encoders, which make their thread
    # real-time when run as root (test_lerobot_io), ran in the pieces' processes, and
    # this one is as it was
    assert os.sched_getscheduler(0) == scheduling
    info = json.loads((root / "meta" / "info.json").read_text())
    assert info["splits"]["meta_test"] == f"{info['total_episodes'] // 2}:{info['total_episodes']}"
    dataset = LeRobotDataset("wtl/gripper_demos", root=root)
    item = dataset[3]
    frame = item["observation.images.scene"]
    assert frame.shape == (3, 220, 300) and 0.05 < float(frame.mean()) < 0.95
    assert item["observation.state"].shape == (25,)
    card = (root / "README.md").read_text()
    assert "observation.images.scene" in card
    _vision_policy_trains_and_acts_on(root, dataset)


@pytest.mark.xdist_group("camera")
def test_camera_frames_decode_the_same_a_few_episodes_at_a_time(camera_demos):
    """The bank's frames are decoded in groups of whole episodes (bounded memory): any group
    size gives the frames of one call over the whole video."""
    from env.gripper.camera import policy_view
    from pipeline.episode_images import decode_groups, load_episode_images, video_keys
    from pipeline.lerobot_io import episode_bounds, read_columns

    assert decode_groups([0, 1, 2, 3], np.array([3, 4, 2, 5]), 6) == [[0], [1, 2], [3]]
    assert decode_groups([2, 0], np.array([9, 1, 9]), 4) == [[2], [0]]  # too long: alone
    root = camera_demos[2]
    _, lengths = episode_bounds(read_columns(root, ["episode_index"])["episode_index"])
    key, horizon = video_keys(root)[0], int(lengths.max())
    whole = load_episode_images(root, key, lengths, horizon, policy_view, int(lengths.sum()))
    assert whole[0, 0].any() and not whole[0, lengths[0] :].any()
    for limit in (1, horizon + 1):  # one episode a call; two or so
        grouped = load_episode_images(root, key, lengths, horizon, policy_view, limit)
        np.testing.assert_array_equal(grouped, whole)


def _vision_policy_trains_and_acts_on(root, dataset):
    """The vision path end to end on real frames: the bank's policy views are the decoded
    video's frames, cropped and resized; a vision MIL takes a training step on them and acts
    in image-observation envs."""
    from env.gripper.camera import policy_view
    from pipeline.episode_bank import load_episode_bank
    from pipeline.meta_batches import ImitationSampler
    from pipeline.meta_test import protocol_seeds, run_meta_test
    from pipeline.rollout import image_observations, make_vector_env
    from pipeline.stages.meta_test_rollouts import conditioning_demos
    from pipeline.suites import get_suite
    from policies.contextual.context import to_tensors
    from policies.factory import make_policy

    bank = load_episode_bank(root, ("task_id",), images=True)
    assert bank.images.shape == (bank.num_episodes, bank.states.shape[1], 3, 100, 100)
    item = dataset[3]  # episode 0 is longer than 3 steps (the expert needs > 3)
    decoded = policy_view((item["observation.images.scene"][None] * 255).round().byte())
    diff = np.abs(bank.images[0, 3].astype(int) - decoded[0].astype(int))
    assert diff.mean() < 2.0
    stats = json.loads((root / "meta" / "stats.json").read_text())
    policy = make_policy(
        "wtl_mil",
        25,
        7,
        stats,
        image_key="observation.images.scene",
        state_dims=list(range(7)),
        demo_embedding="temporal_conv",
        subsample_length=20,
        keypoints=4,
        head="mdn",
    )
    batch = ImitationSampler(bank, policy.config, target_steps=3).sample(
        2, np.random.default_rng(0)
    )
    assert batch["demo.observation.images.scene"].shape == (2, 20, 3, 100, 100)
    loss, _ = policy(to_tensors(batch, "cpu"))
    loss.backward()
    assert policy.frame_encoder.net[0].weight.grad.abs().sum() > 0
    assert policy.episode_encoder.net[0].weight.grad.abs().sum() > 0
    suite = get_suite(bank.header["env_id"])
    demos = conditioning_demos(bank, "meta_train", 2)
    envs = make_vector_env(suite.env_id, 2, **image_observations(True))
    seeds = protocol_seeds(0, demos.task_ids)
    result = run_meta_test(suite, envs, demos, {"mil": policy.eval()}, seeds, include_expert=False)
    envs.close()
    assert len(result.episodes["mil"]) == 2
    assert "pixels" in result.episodes["mil"][0].observations


def test_executed_noise_moves_meta_train_demos_and_records_the_experts_commands(
    gripper_demos, tmp_path, monkeypatch
):
    """DART: with ``executed_noise`` the meta-train demos run off the expert's own line while
    their recorded actions stay its commands in the states it saw; held-out demos (what a
    policy is conditioned on at test time) are the noise-free ones, episode for episode."""
    config, _, clean_root = gripper_demos
    noisy_config = copy.deepcopy(config)
    noisy_config.stages["gripper_demos"].params["executed_noise"] = 0.005
    made = run(noisy_config, tmp_path, ["gripper_demos"], quiet=True, log=lambda *_: None)
    root = made["gripper_demos"]
    assert root.name != clean_root.name  # a param of the stage: another version
    clean = load_episode_bank(clean_root, extra=("task_id", "episode_in_task", "split"))
    noisy = load_episode_bank(root, extra=("task_id", "episode_in_task", "split"))
    train = noisy.columns["split"] == SPLITS.index("meta_train")
    held_out = np.flatnonzero(~train)
    assert len(held_out) and (clean.columns["split"] == noisy.columns["split"]).all()
    for e in held_out:
        n = int(clean.lengths[e])
        assert noisy.lengths[e] == n
        np.testing.assert_array_equal(noisy.states[e, :n], clean.states[e, :n])
        np.testing.assert_array_equal(noisy.actions[e, :n], clean.actions[e, :n])
    moved = [
        not np.array_equal(noisy.states[e, :2], clean.states[e, :2]) for e in np.flatnonzero(train)
    ]
    assert np.mean(moved) > 0.9
    tasks = {t.task_id: t for t in noisy.tasks}
    matched = []
    for e in np.flatnonzero(train):
        task_id, k = int(noisy.columns["task_id"][e]), int(noisy.columns["episode_in_task"][e])
        # the env task and expert the recorder used (attempt 0: re-recordings aside)
        style = stream_seed("demo_style", 0, task_id, k, 0)
        task = SUITE.demonstration_task(
            tasks[task_id].facts, k, stream_rng("demonstrator", 0, task_id, k)
        )
        act = SUITE.expert_policy([task], [style])
        n = int(noisy.lengths[e])
        command = np.concatenate([act(noisy.states[e, t : t + 1], t) for t in range(n)])
        matched.append((np.abs(command - noisy.actions[e, :n]).max(axis=1) < 1e-6).mean())
    assert np.mean(matched) > 0.95, matched
    # recorded in pieces side by side, each piece with its episodes' noise: the same files
    monkeypatch.setattr(demos, "SPLIT_MIN_EPISODES", 1)
    pieces = run(noisy_config, tmp_path / "pieces", ["gripper_demos"], quiet=True, jobs=2,
                 log=lambda *_: None)["gripper_demos"]  # fmt: skip
    for data in (root / "data").rglob("*.parquet"):
        assert data.read_bytes() == (pieces / data.relative_to(root)).read_bytes()
    shutil.rmtree(tmp_path)


def test_the_dart_and_4_per_task_demos_are_the_demos_stage_in_every_preset_using_them():
    # gripper_demos_dart's held-out episodes, and gripper_demos_4_per_task's first two demos
    # of every task, stand in for gripper_demos' only while the stages share every other
    # param: a preset that resizes one must resize the others
    config = load_config(ROOT / "stages.yaml")
    for preset in config.presets:
        preset_config = load_config(ROOT / "stages.yaml", preset)
        stages = preset_config.stages
        used = preset_config.upstream_closure(["gripper_eval"])
        clean = stages["gripper_demos"].params
        if "gripper_demos_dart" in used:
            dart = stages["gripper_demos_dart"].params
            assert dart["executed_noise"] > 0, preset
            assert clean["executed_noise"] == 0, preset
            assert {**dart, "executed_noise": 0} == clean, preset
        if "gripper_demos_4_per_task" in used:
            more = stages["gripper_demos_4_per_task"].params
            assert more["demos_per_task"] == 4 and clean["demos_per_task"] == 2, preset
            assert {**more, "demos_per_task": 2} == clean, preset
    default = config.stages  # the default preset, loaded above
    assert default["gripper_mil"].deps["demos"] == default["gripper_mil_maml"].deps["demos"]
    assert default["gripper_mil"].deps["demos"] == "gripper_demos_dart"
    assert default["gripper_bc"].deps["demos"] == "gripper_demos"
    for stage in ("gripper_wtl_trial", "gripper_trials", "gripper_wtl"):
        assert default[stage].deps["demos"] == "gripper_demos_4_per_task", stage
    assert default["gripper_rollouts"].deps["demos"] == "gripper_demos"


def test_4_demos_per_task_keep_the_2_demos_of_every_task_and_add_swapped_ones(
    gripper_demos, tmp_path
):
    """pi_I's trials condition on the 4-per-task stage's first demo and meta-test conditions
    every method on gripper_demos' first: the same episode, state for state."""
    config, _, two_root = gripper_demos
    four_config = copy.deepcopy(config)
    four_config.stages["gripper_demos"].params["demos_per_task"] = 4
    four_root = run(four_config, tmp_path, ["gripper_demos"], quiet=True, log=lambda *_: None)[
        "gripper_demos"
    ]
    extra = ("task_id", "episode_in_task")
    two, four = load_episode_bank(two_root, extra=extra), load_episode_bank(four_root, extra=extra)
    assert four.num_episodes == 2 * two.num_episodes
    of_two = {t.task_id: t.episodes for t in two.tasks}
    for task in four.tasks:
        assert len(task.episodes) == 4
        for k, (a, b) in enumerate(zip(of_two[task.task_id], task.episodes[:2], strict=True)):
            n = int(two.lengths[a])
            assert four.lengths[b] == n and four.columns["episode_in_task"][b] == k
            np.testing.assert_array_equal(four.states[b, :n], two.states[a, :n])
            np.testing.assert_array_equal(four.actions[b, :n], two.actions[a, :n])
        # demos 1 to 3: the swapped arrangement, each with its own layout draw and gripper start
        first_states = [four.states[e, 0] for e in task.episodes[1:]]
        assert not np.array_equal(first_states[0], first_states[1])
        assert not np.array_equal(first_states[1], first_states[2])
    shutil.rmtree(tmp_path)
