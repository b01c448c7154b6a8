"""The scene camera's frames as vision policies see them: cropped, then resized to 100x100.

The one place this happens (paper section 4.2: "we crop and resize image observations from
300x220 to 100x100"; the original code crops 200x280, at random while training and at the
centre at test time). Works on torch tensors, so it runs on the GPU with the policy.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from env.gripper.observation import IMAGE_SIZE as FRAME_SIZE

CROP_SIZE = (200, 280)
POLICY_SIZE = (100, 100)


def crop_and_resize(frames: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
    """(..., 3, 220, 300) frames (uint8 or float in [0, 1]) -> (..., 3, 100, 100) floats.

    With ``generator`` every frame gets its own random crop (training augmentation);
    without, the centre crop (evaluation).
    """
    if tuple(frames.shape[-2:]) != FRAME_SIZE or frames.shape[-3] != 3:
        raise ValueError(
            f"crop_and_resize: expected (..., 3, 220, 300) frames, got {tuple(frames.shape)}"
        )
    lead = frames.shape[:-3]
    images = frames.reshape(-1, 3, *FRAME_SIZE)
    (h, w), (ch, cw) = FRAME_SIZE, CROP_SIZE
    if generator is None:  # one offset for all: a slice (the gather costs ~4x per frame)
        top, left = (h - ch) // 2, (w - cw) // 2
        crops = images[:, :, top : top + ch, left : left + cw]
    else:
        n = images.shape[0]
        top = torch.randint(0, h - ch + 1, (n,), generator=generator)
        left = torch.randint(0, w - cw + 1, (n,), generator=generator)
        crops = crops_at(images, top, left)
    # channels-last, as the gather's permute leaves it: the CNN's conv rounds differently on
    # the two layouts, and a closed-loop rollout turns that last-bit difference into other
    # episodes, so both paths hand the encoder one layout
    crops = crops.contiguous(memory_format=torch.channels_last)
    crops = crops.float() / 255.0 if crops.dtype == torch.uint8 else crops.float()
    resized = F.interpolate(
        crops, size=POLICY_SIZE, mode="bilinear", antialias=True, align_corners=False
    )
    return resized.reshape(*lead, 3, *POLICY_SIZE)


def crops_at(images: torch.Tensor, top: torch.Tensor, left: torch.Tensor) -> torch.Tensor:
    """(n, 3, H, W) images -> (n, 3, 200, 280) crops, frame i's at (``top[i]``, ``left[i]``)."""
    (ch, cw), n = CROP_SIZE, images.shape[0]
    rows = (top[:, None] + torch.arange(ch)).to(images.device)  # (n, ch)
    cols = (left[:, None] + torch.arange(cw)).to(images.device)  # (n, cw)
    batch = torch.arange(n, device=images.device)[:, None, None]
    crops = images.permute(0, 2, 3, 1)[batch, rows[:, :, None], cols[:, None, :]]  # (n, ch, cw, 3)
    return crops.permute(0, 3, 1, 2)


CHUNK = 256  # frames resized per call (bounds the float32 working memory)


def policy_view(frames: np.ndarray | torch.Tensor) -> np.ndarray:
    """(N, H, W, 3) or (N, 3, H, W) uint8 camera frames -> (N, 3, 100, 100) uint8 centre crops."""
    frames = torch.as_tensor(np.asarray(frames))
    if frames.shape[-1] == 3:
        frames = frames.permute(0, 3, 1, 2)
    out = []
    for start in range(0, len(frames), CHUNK):
        view = crop_and_resize(frames[start : start + CHUNK])
        out.append((view * 255.0).round().clamp(0, 255).to(torch.uint8).numpy())
    return np.concatenate(out) if out else np.zeros((0, 3, *POLICY_SIZE), np.uint8)
