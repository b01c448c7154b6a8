"""The CPU vision path: a keypoint encoder trained on meta-train frames, the demos' frames as
``observation.keypoints``, state-space policies on [gripper state, keypoints], trials and
meta-test episodes that see the camera through the same frozen encoder."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from pipeline.config import load_config
from pipeline.lerobot_io import read_columns
from pipeline.runner import run
from policies.blocks.spatial_autoencoder import SpatialAutoencoder

ROOT = Path(__file__).resolve().parent.parent
KEYPOINTS = 4  # 8 numbers after the 25-D state
DIMS = [*range(7), *range(25, 25 + 2 * KEYPOINTS)]
# the vision_cpu preset's wiring (stages.yaml) at a few steps: 1 train and 1 test object set
TINY = f"""
  keypoints_tiny:
    gripper_demos: {{images: true, extra_train_tasks: 0, train_sets: 1, val_sets: 0,
                    test_sets: 1, batch_envs: 8}}
    gripper_keypoint_encoder: {{keypoints: {KEYPOINTS}, channels: 8, target_size: 16,
                               steps: 10, batch_windows: 4, log_every: 5}}
    gripper_bc: &tiny
      {{steps: 10, batch_tasks: 4, seeds: [0], snapshots: 1, log_every: 5,
       deps: {{demos: gripper_keypoint_demos}},
       policy_config: {{<<: *gripper_policy, state_dims: {DIMS}}}}}
    gripper_mil: {{<<: *tiny, policy_config: {{<<: *gripper_policy, state_dims: {DIMS},
                  demo_embedding: temporal_conv}}}}
    gripper_wtl_trial: {{<<: *tiny, policy_config: {{<<: *gripper_policy, state_dims: {DIMS},
                        demo_embedding: temporal_conv}}}}
    gripper_trials: {{trials_per_task: 1, batch_envs: 8, deps: {{demos: gripper_keypoint_demos}}}}
    gripper_wtl:
      <<: *tiny
      policy_config: {{<<: *gripper_policy, state_dims: {DIMS}, demo_embedding: temporal_conv,
                      trial_embedding: temporal_conv, use_trial_success: true}}
    gripper_rollouts: {{n_tasks: 2, curve_tasks: 1, batch_envs: 4,
                       deps: {{demos: gripper_keypoint_demos, mil_maml: null}}}}
"""


@pytest.fixture(scope="module")
def keypoint_pipeline(tmp_path_factory):
    folder = tmp_path_factory.mktemp("keypoints")
    stages = folder / "stages.yaml"
    text = (ROOT / "stages.yaml").read_text()
    assert text.rstrip().splitlines()[-1].startswith("    "), "presets must end stages.yaml"
    stages.write_text(text.rstrip() + "\n" + TINY)
    config = load_config(stages, "keypoints_tiny")
    made = run(config, folder / "out", ["gripper_eval"], quiet=True, log=lambda *_: None, jobs=1)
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
    # policies see [state, keypoints]
    bank = load_episode_bank(root)
    assert bank.states.shape[-1] == 25 + 2 * KEYPOINTS
    assert bank.images is None


def test_trials_and_rollouts_see_the_camera_through_the_same_encoder(keypoint_pipeline):
    _, made = keypoint_pipeline
    for stage in ("gripper_trials", "gripper_rollouts"):
        info = json.loads((made[stage] / "meta" / "info.json").read_text())
        assert info["features"]["observation.state"]["shape"] == [25]
        assert info["features"]["observation.keypoints"]["shape"] == [2 * KEYPOINTS]
        columns = read_columns(made[stage], ["observation.keypoints"])
        values = columns["observation.keypoints"]
        assert np.abs(values).max() <= 1.0 and values.std() > 0  # encoded, not zeros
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
