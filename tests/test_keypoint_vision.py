"""The CPU vision path: a keypoint encoder trained on meta-train frames, the demos' frames as
``observation.keypoints``, state-space policies on [gripper state, keypoints], trials and
meta-test episodes that see the camera through the same frozen encoder."""

import json

import numpy as np
import pytest
import torch
from conftest import KEYPOINTS

from pipeline.lerobot_io import read_columns
from pipeline.runner import run
from policies.blocks.spatial_autoencoder import SpatialAutoencoder

# one xdist worker runs these and the images test around one camera demos dataset
pytestmark = pytest.mark.xdist_group("camera")


@pytest.fixture(scope="module")
def keypoint_pipeline(camera_demos):
    config, out, _, _ = camera_demos
    made = run(config, out, ["gripper_eval"], quiet=True, log=lambda *_: None, jobs=1)
    return config, made


def test_the_demos_frames_become_keypoints_by_the_frozen_encoder(keypoint_pipeline):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from pipeline.episode_bank import load_episode_bank
    from pipeline.keypoint_encoder import encode_frames, load_encoder

    _, made = keypoint_pipeline
    source, root = made["gripper_demos"], made["gripper_keypoint_demos"]
    assert not (root / "videos").exists()  # the frames are gone, their keypoints stay
    stock = LeRobotDataset("wtl/gripper_keypoint_demos", root=root)
    assert stock[0]["observation.state"].shape == (25,)
    assert stock[0]["observation.keypoints"].shape == (2 * KEYPOINTS,)
    ours, theirs = read_columns(root, ["action"]), read_columns(source, ["action"])
    np.testing.assert_array_equal(ours["action"], theirs["action"])
    # the dataset carries its encoder, and its keypoints are that encoder's of each frame
    header = json.loads((root / "meta" / "wtl_tasks.json").read_text())
    encoder = load_encoder(root / header["keypoint_encoder"])
    views = load_episode_bank(source, images=True).images
    keypoints = read_columns(root, ["observation.keypoints", "episode_index", "frame_index"])
    first = keypoints["episode_index"] == 1
    np.testing.assert_allclose(
        keypoints["observation.keypoints"][first],
        encode_frames(encoder, views[1, : first.sum()]),
        atol=1e-5,
    )
    assert np.abs(keypoints["observation.keypoints"]).max() <= 1.0
    # trained with the pose term (the tiny preset's): the 5 parts' x, y, z, and its loss logged
    assert (
        json.loads((root / header["keypoint_encoder"] / "config.json").read_text())["pose_dim"]
        == 15
    )
    log = (made["gripper_keypoint_encoder"] / "train_log.csv").read_text().splitlines()
    assert log[0] == "step,loss,reconstruction,pose" and len(log) == 3
    # policies see [state, keypoints]
    bank = load_episode_bank(root)
    assert bank.states.shape[-1] == 25 + 2 * KEYPOINTS
    assert bank.images is None


def test_trials_and_rollouts_see_the_camera_through_the_same_encoder(keypoint_pipeline):
    _, made = keypoint_pipeline
    # pi_I is MIL's checkpoints, sampled (the preset gives it MIL's settings): not trained
    assert "gripper_wtl_trial_of_mil" in made and "gripper_wtl_trial" not in made
    for stage in ("gripper_trials", "gripper_rollouts"):
        info = json.loads((made[stage] / "meta" / "info.json").read_text())
        assert info["features"]["observation.state"]["shape"] == [25]
        assert info["features"]["observation.keypoints"]["shape"] == [2 * KEYPOINTS]
        columns = read_columns(made[stage], ["observation.keypoints"])
        values = columns["observation.keypoints"]
        assert np.abs(values).max() <= 1.0 and values.std() > 0  # encoded, not zeros
    # the viewer shows the 25-D state as the state and the keypoints beside it
    from pipeline.viz import DatasetView

    steps = DatasetView.open(made["gripper_rollouts"]).steps(0)
    assert steps["observation.state"].shape[1] == 25
    assert steps["observation.keypoints"].shape[1] == 2 * KEYPOINTS
    results = json.loads((made["gripper_eval"] / "meta" / "wtl_results.json").read_text())
    assert set(results["gripper_keypoints"]) >= {"bc", "mil", "wtl_trial", "wtl", "expert"}
    assert results["gripper_keypoints"]["expert"]["mean"] == 1.0


def test_the_keypoint_env_appends_the_encoders_keypoints_of_its_render():
    import gymnasium as gym

    import env  # noqa: F401
    from env.gripper.camera import policy_view
    from pipeline.keypoint_encoder import KeypointObservation, encode_frames

    torch.manual_seed(0)
    encoder = SpatialAutoencoder(keypoints=3, channels=4).eval()
    wrapped = KeypointObservation(
        gym.make("wtl/Gripper-v0", obs_type="pixels_agent_pos"), encoder, policy_view
    )
    obs, _ = wrapped.reset(seed=3)
    assert obs.shape == (25 + 6,) and wrapped.observation_space.contains(obs)
    inner, _ = gym.make("wtl/Gripper-v0", obs_type="pixels_agent_pos").reset(seed=3)
    np.testing.assert_allclose(obs[:25], inner["environment_state"])
    expected = encode_frames(encoder, policy_view(inner["pixels"][None].copy()))[0]
    np.testing.assert_allclose(obs[25:], expected, atol=1e-6)
    assert np.abs(expected).max() <= 1.0 and np.ptp(expected) > 0
    wrapped.close()


def test_the_spatial_autoencoder_learns_to_rebuild_its_frames():
    """Frames of a bright square at random places: the reconstruction error halves as the
    keypoints learn where the square is."""
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    frames = np.zeros((64, 3, 3, 40, 40), np.float32)
    for i in range(64):
        for t in range(3):
            y, x = rng.integers(4, 30, size=2)
            frames[i, t, :, y : y + 6, x : x + 6] = 1.0
    model = SpatialAutoencoder(keypoints=4, channels=8, strides=(2, 1, 1), target_size=10)
    optimizer = torch.optim.Adam(model.parameters(), lr=3e-3)
    images = torch.as_tensor(frames)
    losses = []
    for _ in range(150):
        loss, logged = model.loss(images, smoothness=0.0)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        losses.append(logged["reconstruction"])
    assert np.mean(losses[-10:]) < 0.5 * np.mean(losses[:3])
    keypoints = model.keypoints(images[:, 0])
    assert keypoints.shape == (64, 8) and keypoints.abs().max() <= 1.0


def test_the_pose_term_puts_the_keypoints_where_the_scene_positions_are():
    """Frames of a dim square (barely worth reconstructing) at random places, its position
    as the pose target: with the pose term the head finds it, without it the keypoints say
    little; and the gripper's positions order its objects left to right."""
    from pipeline.scene_positions import gripper_positions

    rng = np.random.default_rng(0)
    frames = np.zeros((64, 3, 3, 40, 40), np.float32)
    where = rng.integers(4, 30, size=(64, 3, 2))
    for i, t in np.ndindex(64, 3):
        y, x = where[i, t]
        frames[i, t, :, y : y + 6, x : x + 6] = 0.05
    poses = torch.as_tensor((where - where.mean()) / where.std(), dtype=torch.float32)
    errors = {}
    for weight in (0.0, 1.0):
        torch.manual_seed(0)
        model = SpatialAutoencoder(
            keypoints=4, channels=8, strides=(2, 1, 1), target_size=10, pose_dim=2
        )
        optimizer = torch.optim.Adam(model.parameters(), lr=3e-3)
        for _ in range(150):
            loss, logged = model.loss(torch.as_tensor(frames), 0.0, poses, weight)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
        with torch.no_grad():
            keypoints = model.keypoints(torch.as_tensor(frames).flatten(0, 1)).double().numpy()
        # a least-squares read-out of the positions from the keypoints
        design = np.c_[keypoints, np.ones(len(keypoints))]
        target = poses.flatten(0, 1).double().numpy()
        fit = np.linalg.lstsq(design, target, rcond=None)[0]
        errors[weight] = float(np.sqrt(((design @ fit - target) ** 2).mean()))
    assert "pose" in logged and errors[1.0] < 0.5 * errors[0.0], errors
    with pytest.raises(ValueError, match="pose_dim"):
        SpatialAutoencoder(keypoints=2, channels=4, strides=(2,)).loss(
            torch.as_tensor(frames), 0.0, poses, 1.0
        )
    state = np.zeros((2, 25))
    state[:, 7], state[:, 13] = [0.2, -0.1], [-0.3, 0.4]  # object 0 right, then left
    parts = gripper_positions(state)
    assert list(parts["left object"][:, 0]) == [-0.3, -0.1]
    assert list(parts["right object"][:, 0]) == [0.2, 0.4]


def test_wtl_eval_runs_a_keypoint_policy_in_the_camera_env(keypoint_pipeline, tmp_path):
    from pipeline.cli import main

    _, made = keypoint_pipeline
    argv = [
        "eval",
        f"--policy.path={made['gripper_mil'] / 'seed_0'}",
        "--env.type=gripper",
        "--eval.n_episodes=2",
        f"--demos.root={made['gripper_keypoint_demos']}",
        "--eval.videos=1",
        f"--output_dir={tmp_path}",
    ]
    assert main(argv) == 0
    overall = json.loads((tmp_path / "eval_info.json").read_text())["overall"]
    assert overall["n_episodes"] == 2 and len(overall["video_paths"]) == 1
