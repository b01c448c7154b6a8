"""A deep spatial autoencoder (Finn et al., 2016): camera frames -> 2-D keypoints, learnt by
reconstructing a small copy of the frame from the keypoints alone.

The encoder is the paper's vision network (``VisionEncoder``: convolutions, spatial softmax);
the decoder one linear layer from the keypoints to a ``target_size`` RGB copy of the frame,
so the keypoints must say where the things that change between frames are (the gripper, the
objects, the buttons): the static table goes into the decoder's bias. A smoothness term
penalises a keypoint's acceleration over consecutive frames. Trained once on meta-train
frames and frozen, it turns every frame into ``2 * keypoints`` numbers that state-space
policies read beside the gripper's state (the CPU vision preset, docs/vision.md).

Reconstruction alone need not place a keypoint on a small object (the table is most of the
error). With ``pose_dim`` > 0 a linear head also regresses the scene's positions (the
simulator's, known for training frames only) from the keypoints: the pose pretraining of the
vision layers in Levine et al. (2016), here as an auxiliary term. The head is not used to
encode: the keypoints stay the only output.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from policies.blocks.vision import VisionEncoder


class SpatialAutoencoder(nn.Module):
    def __init__(
        self,
        keypoints: int = 16,
        channels: int = 32,
        strides: tuple[int, ...] = (2, 2, 1, 1, 1),
        target_size: int = 32,
        pose_dim: int = 0,
    ):
        super().__init__()
        self.encoder = VisionEncoder(channels, strides, keypoints)
        self.target_size = target_size
        self.decoder = nn.Linear(self.encoder.output_dim, 3 * target_size * target_size)
        self.pose_head = nn.Linear(self.encoder.output_dim, pose_dim) if pose_dim else None

    @property
    def output_dim(self) -> int:
        return self.encoder.output_dim

    def target(self, images: Tensor) -> Tensor:
        """(B, 3, H, W) images in [0, 1] -> the (B, 3 * s * s) copy the decoder rebuilds."""
        small = F.interpolate(images, size=self.target_size, mode="area")
        return small.flatten(1)

    def loss(
        self,
        images: Tensor,
        smoothness: float = 0.0,
        poses: Tensor | None = None,
        pose_weight: float = 0.0,
    ) -> tuple[Tensor, dict[str, float]]:
        """``images``: (B, T, 3, H, W) in [0, 1], T consecutive frames of one episode per row
        (T >= 3 for the smoothness term). Mean squared reconstruction error, plus
        ``smoothness`` x the keypoints' mean squared acceleration, plus ``pose_weight`` x the
        pose head's mean squared error on ``poses`` (B, T, pose_dim), standardised."""
        b, t = images.shape[:2]
        frames = images.flatten(0, 1)
        keypoints = self.encoder(frames)
        reconstruction = F.mse_loss(self.decoder(keypoints), self.target(frames))
        loss, logged = reconstruction, {"reconstruction": float(reconstruction.detach())}
        if smoothness > 0 and t >= 3:
            path = keypoints.reshape(b, t, -1)
            acceleration = path[:, 2:] - 2 * path[:, 1:-1] + path[:, :-2]
            loss = loss + smoothness * acceleration.pow(2).mean()
        if pose_weight > 0:
            if self.pose_head is None or poses is None:
                raise ValueError("a pose term needs pose_dim > 0 and the frames' poses")
            pose = F.mse_loss(self.pose_head(keypoints), poses.flatten(0, 1))
            loss, logged["pose"] = loss + pose_weight * pose, float(pose.detach())
        return loss, logged

    @torch.no_grad()
    def keypoints(self, images: Tensor) -> Tensor:
        """(N, 3, H, W) uint8 or [0, 1] images -> (N, 2 * keypoints) in [-1, 1]."""
        images = images.float() / 255.0 if images.dtype == torch.uint8 else images.float()
        return self.encoder(images)
