"""How much of the scene a keypoint encoder's keypoints say: a probe from a keypoint dataset's
``observation.keypoints`` to the positions its ``observation.state`` records, fitted on
meta-train frames and scored on meta-val frames.

A policy on [gripper state, keypoints] can only grasp an object whose position the
keypoints carry, so this scores an encoder in seconds, before a whole pipeline is trained
on it: per part, the probe's root-mean-square error in cm, beside the error of predicting
the meta-train mean (what keypoints that say nothing would give). Ridge regression on the
keypoints and, as the ``quadratic`` probe, on them and their pairwise products (a keypoint's
image position is not a linear function of the table position when the camera looks down at
an angle, and which keypoint follows which object can depend on the scene).

Run:  uv run python benchmarks/keypoint_probe.py outputs/gripper_keypoint_demos/<version> ...
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pipeline.episode_bank import KEYPOINTS
from pipeline.lerobot_io import read_columns
from pipeline.scene_positions import POSITIONS
from pipeline.tasks import SPLITS, read_tasks

RIDGE = 1e-3  # on standardised features: enough to keep the quadratic fit well posed


def quadratic(features: np.ndarray) -> np.ndarray:
    """[x, x_i * x_j for i <= j]: the pairwise products beside the features."""
    i, j = np.triu_indices(features.shape[1])
    return np.concatenate([features, features[:, i] * features[:, j]], axis=1)


def ridge_rmse(train_x, train_y, test_x, test_y, ridge: float = RIDGE) -> np.ndarray:
    """Per target column, the RMSE on ``test`` of ridge regression fitted on ``train``
    (features standardised on ``train``, an unpenalised intercept)."""
    mean, std = train_x.mean(0), train_x.std(0) + 1e-8
    a, b = (train_x - mean) / std, (test_x - mean) / std
    y_mean = train_y.mean(0)
    gram = a.T @ a + ridge * len(a) * np.eye(a.shape[1])
    weights = np.linalg.solve(gram, a.T @ (train_y - y_mean))
    residual = b @ weights + y_mean - test_y
    return np.sqrt((residual**2).mean(0))


def probe(root: Path) -> dict[str, dict[str, float]]:
    """part -> {"mean", "linear", "quadratic"}: meta-val position RMSE in cm (over x, y, z)."""
    data = read_columns(root, ["observation.state", KEYPOINTS, "split"])
    split = np.asarray(data["split"]).reshape(-1)  # SPLITS' index
    train, test = split == SPLITS.index("meta_train"), split == SPLITS.index("meta_val")
    if not train.any() or not test.any():
        raise ValueError(f"{root}: needs meta_train and meta_val frames")
    state, keypoints = data["observation.state"], data[KEYPOINTS].astype(np.float64)
    features = {"linear": keypoints, "quadratic": quadratic(keypoints)}
    out = {}
    header, _ = read_tasks(root)
    for part, y in POSITIONS[header["env_id"]](state.astype(np.float64)).items():
        row = {"mean": np.sqrt(((y[test] - y[train].mean(0)) ** 2).mean(0))}
        for name, x in features.items():
            row[name] = ridge_rmse(x[train], y[train], x[test], y[test])
        # cm, the norm over x, y, z of the per-axis RMSEs
        out[part] = {k: float(100 * np.sqrt((v**2).sum())) for k, v in row.items()}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("datasets", nargs="+", type=Path, help="keypoint dataset dirs")
    parser.add_argument("--json", type=Path, help="also write the table here")
    args = parser.parse_args()
    tables = {}
    for root in args.datasets:
        encoder = json.loads((root / "meta" / "keypoint_encoder" / "config.json").read_text())
        tables[str(root)] = {"encoder": encoder, "rmse_cm": probe(root)}
        print(f"{root}  encoder {encoder}")
        print(f"  {'part':12s} {'mean':>7s} {'linear':>7s} {'quadratic':>9s}  (meta-val RMSE, cm)")
        for part, row in tables[str(root)]["rmse_cm"].items():
            print(f"  {part:12s} {row['mean']:7.2f} {row['linear']:7.2f} {row['quadratic']:9.2f}")
    if args.json:
        args.json.write_text(json.dumps(tables, indent=2) + "\n")


if __name__ == "__main__":
    main()
