"""The CPU vision path's frozen keypoint encoder: on disk, in envs, in datasets.

On disk: ``config.json`` (the ``SpatialAutoencoder``'s arguments) and ``model.safetensors``,
in a checkpoint dir of its own or a dataset's ``meta/keypoint_encoder/`` (a keypoint dataset
carries the encoder its keypoints came from, named in its task table). In envs: a gymnasium
observation wrapper that renders, encodes and appends the keypoints to the state, so trials
and meta-test episodes see what the training data saw. In datasets: ``KeypointColumns``
writes them back out as ``observation.keypoints``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from safetensors.torch import load_file, save_file

from pipeline.episode_bank import KEYPOINTS
from pipeline.rollout import Episode, image_observations, make_vector_env
from pipeline.suites import get_suite
from policies.blocks.spatial_autoencoder import SpatialAutoencoder

CONFIG_FILE, WEIGHTS_FILE = "config.json", "model.safetensors"
CHUNK = 512  # frames encoded per call (bounds the activations' memory)


def save_encoder(model: SpatialAutoencoder, config: dict, root: Path) -> None:
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    (root / CONFIG_FILE).write_text(json.dumps(config, indent=2, sort_keys=True) + "\n")
    save_file({k: v.contiguous() for k, v in model.state_dict().items()}, root / WEIGHTS_FILE)


def load_encoder(root: Path, device: str = "cpu") -> SpatialAutoencoder:
    root = Path(root)
    config_file = root / CONFIG_FILE
    if not config_file.is_file() or not (root / WEIGHTS_FILE).is_file():
        raise FileNotFoundError(
            f"{root}: not a keypoint encoder ({CONFIG_FILE} and {WEIGHTS_FILE} expected)"
        )
    config = json.loads(config_file.read_text())
    try:
        model = SpatialAutoencoder(**config)
    except TypeError as err:
        raise ValueError(f"{config_file}: {err}") from None
    model.load_state_dict(load_file(root / WEIGHTS_FILE))
    return model.to(device).eval()


def encode_frames(model: SpatialAutoencoder, views: np.ndarray) -> np.ndarray:
    """(N, 3, H, W) uint8 policy views -> (N, 2 * keypoints) float32 keypoints."""
    device = next(model.parameters()).device
    out = [
        model.keypoints(torch.as_tensor(views[i : i + CHUNK], device=device)).cpu().numpy()
        for i in range(0, len(views), CHUNK)
    ]
    return np.concatenate(out).astype(np.float32) if out else np.zeros((0, model.output_dim))


class KeypointObservation(gym.ObservationWrapper):
    """An env with camera observations (``obs_type="pixels_agent_pos"``) seen through a frozen
    keypoint encoder: each observation becomes [the env's full state, the keypoints of the
    policy view of its frame], a flat array as a state env's, so every policy, expert and
    writer that reads states reads it (the experts and the suites' writers the state's
    first dims, the policies the keypoints through ``state_dims``)."""

    def __init__(self, env: gym.Env, encoder: SpatialAutoencoder, policy_view):
        super().__init__(env)
        self.encoder, self.policy_view = encoder, policy_view
        state = env.observation_space["environment_state"]
        width = state.shape[0] + encoder.output_dim
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (width,), state.dtype)

    def observation(self, obs: dict) -> np.ndarray:
        state = obs["environment_state"]
        frame = np.ascontiguousarray(obs["pixels"])[None]  # a render may be a flipped view
        keypoints = encode_frames(self.encoder, self.policy_view(frame))[0]
        return np.concatenate([state, keypoints.astype(state.dtype)])


def encoder_of(dataset: Path | None, header: dict) -> Path | None:
    """The keypoint encoder a dataset's keypoints came from (its task table names it)."""
    relative = header.get("keypoint_encoder")
    return Path(dataset) / relative if relative else None


def _keypoint_wrapper(dataset: Path | None, header: dict):
    """The wrapper an env of ``dataset``'s tasks needs (None: the dataset has no keypoints)."""
    encoder_dir = encoder_of(dataset, header)
    if encoder_dir is None:
        return None
    encoder, view = load_encoder(encoder_dir), get_suite(header["env_id"]).policy_view
    return lambda env: KeypointObservation(env, encoder, view)


def dataset_envs(dataset: Path | None, header: dict, num_envs: int, images: bool = False):
    """A vector env for acting on the tasks of ``dataset`` (its task table's ``header``): its
    env, with camera observations for image policies, and seen through the dataset's
    keypoint encoder where its episodes carry keypoints."""
    wrapper = _keypoint_wrapper(dataset, header)
    if wrapper is None:
        return make_vector_env(header["env_id"], num_envs, **image_observations(images))
    return make_vector_env(
        header["env_id"], num_envs, **image_observations(True), wrappers=[wrapper]
    )


def dataset_env(dataset: Path | None, header: dict, **kwargs) -> gym.Env:
    """One env like ``dataset_envs``' sub-envs (``kwargs``: gym.make's, e.g. render_mode)."""
    wrapper = _keypoint_wrapper(dataset, header)
    if wrapper is None:
        return gym.make(header["env_id"], **kwargs)
    return wrapper(gym.make(header["env_id"], **image_observations(True), **kwargs))


@dataclass(frozen=True)
class KeypointColumns:
    """How a stage writes the episodes it ran in ``dataset_envs``: the keypoints, which its
    observations carry after the state, as ``observation.keypoints`` (none without)."""

    state_dim: int | None = None  # None: the dataset has no keypoints
    width: int = 0

    @classmethod
    def of(cls, dataset: Path, header: dict) -> KeypointColumns:
        encoder_dir = encoder_of(dataset, header)
        if encoder_dir is None:
            return cls()
        state_dim = get_suite(header["env_id"]).features()["observation.state"]["shape"][0]
        config = json.loads((encoder_dir / CONFIG_FILE).read_text())
        return cls(state_dim, 2 * int(config["keypoints"]))

    @property
    def features(self) -> dict[str, dict]:
        return {} if self.state_dim is None else {KEYPOINTS: keypoint_feature(self.width)}

    def split(self, episode: Episode) -> tuple[Episode, dict[str, np.ndarray]]:
        """(the episode with its state observations, its keypoint column or nothing)."""
        if self.state_dim is None:
            return episode, {}
        obs = episode.observations
        state = replace(episode, observations=obs[:, : self.state_dim])
        return state, {KEYPOINTS: obs[:, self.state_dim :].astype(np.float32)}


def keypoint_feature(dim: int) -> dict:
    names = [f"keypoint_{i // 2}_{'xy'[i % 2]}" for i in range(dim)]
    return {"dtype": "float32", "shape": (dim,), "names": names}
