"""The CPU vision path's perception: a spatial autoencoder trained once on meta-train frames.

Reads a demos dataset with the scene camera, decodes every meta-train demonstration's frames
into the policies' 100x100 view, and trains ``SpatialAutoencoder`` (policies/blocks) on
windows of consecutive frames: reconstruction of a small copy of each frame from its
keypoints, plus a smoothness term, and with ``pose_weight`` > 0 a regression of the frames'
scene positions (pipeline.scene_positions) from the keypoints. No meta_val or meta-test frame
is seen. The output is the
frozen encoder (``pipeline.keypoint_encoder``) and its loss log; ``keypoint_demos`` turns a
dataset's frames into keypoints with it.
"""

from __future__ import annotations

import csv
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
import torch

from pipeline.checkpoints import resolve_device
from pipeline.episode_bank import load_episode_bank
from pipeline.keypoint_encoder import save_encoder
from pipeline.registry import stage
from pipeline.scene_positions import scene_positions
from pipeline.seeds import small_seed, stream_rng
from pipeline.typecheck import AtLeast, Device, Positive
from policies.blocks.spatial_autoencoder import SpatialAutoencoder


@dataclass
class KeypointEncoderParams:
    keypoints: Positive = 16  # 2-D keypoints per frame: the encoder gives 2x this many numbers
    channels: Positive = 32
    target_size: Positive = 32  # the decoder rebuilds an RGB copy of this size
    steps: Positive = 3000
    batch_windows: Positive = 32  # windows of consecutive frames per step
    window: Annotated[int, AtLeast(1)] = 3  # frames per window (>= 3 for the smoothness term)
    smoothness: Annotated[float, AtLeast(0.0)] = 1.0
    # x the pose head's error on the meta-train frames' standardised scene positions; 0: the
    # plain autoencoder
    pose_weight: Annotated[float, AtLeast(0.0)] = 0.0
    lr: Annotated[float, AtLeast(0.0)] = 1e-3
    seed: int = 0
    log_every: Positive = 100
    device: Device = "auto"


def _windows(lengths: np.ndarray, episodes: np.ndarray, n: int, window: int, rng) -> tuple:
    """``n`` random (episode, first frame) windows of ``window`` frames inside episodes."""
    picked = rng.choice(episodes, size=n)
    starts = (rng.random(n) * (lengths[picked] - window + 1)).astype(int)
    return picked, starts


def _standardised_positions(bank, episodes: np.ndarray) -> np.ndarray:
    """(E, horizon, D) scene positions of every frame of ``bank``, standardised by the mean
    and deviation over ``episodes``' frames (the pose term weighs every coordinate alike)."""
    states = bank.states  # a demos dataset's: the env's state (the positions read its dims)
    n, horizon = states.shape[:2]
    positions = scene_positions(bank.header["env_id"], states.reshape(n * horizon, -1))
    positions = positions.reshape(n, horizon, -1)
    valid = np.arange(horizon)[None] < bank.lengths[episodes, None]
    seen = positions[episodes][valid]
    return ((positions - seen.mean(0)) / (seen.std(0) + 1e-6)).astype(np.float32)


@stage(
    "train_keypoint_encoder", params=KeypointEncoderParams, output="checkpoint", inputs=("demos",)
)
def train_keypoint_encoder(params: KeypointEncoderParams, ctx) -> None:
    bank = load_episode_bank(ctx.inputs["demos"], images=True)
    train = np.array([e for t in bank.tasks_in("meta_train") for e in t.episodes])
    if len(train) == 0:
        raise ValueError(f"{ctx.inputs['demos']}: no meta_train demonstrations to train on")
    usable = train[bank.lengths[train] >= params.window]
    if len(usable) == 0:
        raise ValueError(
            f"train_keypoint_encoder.window: {params.window} frames is longer "
            "than every meta_train demonstration"
        )
    device = resolve_device(params.device)
    torch.manual_seed(small_seed("training", params.seed))
    rng = stream_rng("training", params.seed)
    config = {
        "keypoints": params.keypoints,
        "channels": params.channels,
        "target_size": params.target_size,
    }
    poses = None
    if params.pose_weight > 0:
        poses = _standardised_positions(bank, train)
        config["pose_dim"] = poses.shape[-1]
    model = SpatialAutoencoder(**config).to(device)
    optimizer = torch.optim.Adam(model.parameters(), lr=params.lr)
    offsets = np.arange(params.window)
    bar = ctx.progress(params.steps, "keypoint encoder", unit="step")
    rows, window, started = [], [], time.perf_counter()
    for step in range(1, params.steps + 1):
        episodes, starts = _windows(bank.lengths, usable, params.batch_windows, params.window, rng)
        frames = bank.images[episodes[:, None], starts[:, None] + offsets]  # (B, W, 3, H, W)
        images = torch.as_tensor(frames, device=device).float() / 255.0
        targets = None
        if poses is not None:
            window_poses = poses[episodes[:, None], starts[:, None] + offsets]
            targets = torch.as_tensor(window_poses, device=device)
        loss, logged = model.loss(images, params.smoothness, targets, params.pose_weight)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        window.append({"loss": float(loss.detach()), **logged})
        if step % params.log_every == 0 or step == params.steps:
            means = {k: float(np.mean([w[k] for w in window])) for k in window[0]}
            rows.append({"step": step, **means})
            window = []
            bar.set_postfix(loss=f"{means['loss']:.5f}")
        bar.update(1)
    out = Path(ctx.output)
    save_encoder(model.cpu(), config, out)
    with open(out / "train_log.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    ctx.timings["steps_per_s"] = params.steps / (time.perf_counter() - started)
