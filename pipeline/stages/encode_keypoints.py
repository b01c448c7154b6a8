"""A camera dataset's frames as keypoints: a new LeRobot dataset with ``observation.keypoints``.

Every episode of the input dataset (a suite's episodes with the scene camera) is copied
frame by frame, its video replaced by ``observation.keypoints``: the frozen keypoint encoder
(``train_keypoint_encoder``) applied to the suite's policy view of each frame. The encoder
goes with the dataset (``meta/keypoint_encoder/``, named in the task table), so whoever reads
it can turn new camera frames into the same keypoints. Policies that read the keypoints see
them after the state (``pipeline.episode_bank``), at state-space speed.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from data_cards import render_card
from pipeline.episode_bank import KEYPOINTS
from pipeline.episode_images import load_episode_images, video_keys
from pipeline.keypoint_encoder import encode_frames, keypoint_feature, load_encoder
from pipeline.lerobot_io import DEFAULT_KEYS, StateDatasetWriter, episode_bounds, read_columns
from pipeline.registry import stage
from pipeline.suites import get_suite
from pipeline.tasks import SPLITS, read_tasks, split_ranges, write_tasks

ENCODER_DIR = "meta/keypoint_encoder"


@dataclass
class EncodeKeypointsParams:
    pass  # everything comes from the inputs: the episodes and the frozen encoder


@stage(
    "encode_keypoints",
    params=EncodeKeypointsParams,
    output="dataset",
    inputs=("episodes", "encoder"),
)
def encode_keypoints(params: EncodeKeypointsParams, ctx) -> None:
    source = Path(ctx.inputs["episodes"])
    header, tasks = read_tasks(source)
    suite = get_suite(header["env_id"])
    keys = video_keys(source)
    if not keys or suite.policy_view is None:
        raise ValueError(f"{source}: no camera video to encode (made without images?)")
    info = json.loads((source / "meta" / "info.json").read_text())
    columns = [
        k for k, f in info["features"].items() if k not in DEFAULT_KEYS and f["dtype"] != "video"
    ]
    data = read_columns(source, [*columns, "episode_index"])
    episode = data.pop("episode_index")
    starts, lengths = episode_bounds(episode)
    n = len(starts)
    views = load_episode_images(source, keys[0], lengths, int(lengths.max()), suite.policy_view)
    encoder = load_encoder(ctx.inputs["encoder"])
    bar = ctx.progress(n, "keypoints", unit="ep")
    features = {k: info["features"][k] for k in columns}
    writer = None
    description = {e: t.description for t in tasks for e in t.episodes}
    for e in range(n):
        frames = {k: v[starts[e] : starts[e] + lengths[e]] for k, v in data.items()}
        frames[KEYPOINTS] = encode_frames(encoder, views[e, : lengths[e]])
        if writer is None:  # the keypoints' width is the encoder's
            features[KEYPOINTS] = keypoint_feature(frames[KEYPOINTS].shape[1])
            writer = StateDatasetWriter(
                ctx.output, f"wtl/{ctx.stage}", info["fps"], features, info.get("robot_type")
            )
        writer.add_episode(frames, description[e])
        bar.update(1)
    writer.finalize(splits=split_ranges(tasks))
    shutil.copytree(
        ctx.inputs["encoder"],
        Path(ctx.output) / ENCODER_DIR,
        ignore=shutil.ignore_patterns("train_log.csv", "wtl_*.json"),
    )
    extra = {k: v for k, v in header.items() if k not in ("env_id", "tasks")}
    write_tasks(ctx.output, header["env_id"], tasks, **extra, keypoint_encoder=ENCODER_DIR)
    episodes_input = ctx.lineage["inputs"]["episodes"]
    render_card(
        ctx.output,
        repo_id=f"wtl/{ctx.stage}",
        title=f"Watch-Try-Learn {suite.name} episodes as keypoints",
        description=(
            f"The episodes of `{episodes_input['stage']}` version `{episodes_input['version']}`"
            f", frame by frame, with the scene camera replaced by "
            f"`{KEYPOINTS}`: {features[KEYPOINTS]['shape'][0] // 2} 2-D keypoints per frame "
            "from a spatial autoencoder trained on the meta-train demonstrations' frames and "
            f"then frozen (its weights in `{ENCODER_DIR}/`). Every other feature is the "
            "source's."
        ),
        lineage=ctx.lineage,
        feature_docs={
            **suite.feature_docs,
            KEYPOINTS: "spatial-softmax keypoints (x, y in [-1, 1]) of the policy's view of "
            "the scene camera, by the encoder in meta/keypoint_encoder",
        },
        splits=[
            {
                "name": s,
                "tasks": sum(t.split == s for t in tasks),
                "episodes": sum(len(t.episodes) for t in tasks if t.split == s),
            }
            for s in SPLITS
        ],
        summary={
            "env": header["env_id"],
            "keypoints per frame": features[KEYPOINTS]["shape"][0] // 2,
            "episodes": n,
        },
        tags=[suite.name, "keypoints"],
    )
