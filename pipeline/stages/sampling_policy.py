"""WTL's Phase I policy pi_I made from MIL's checkpoints instead of trained again.

pi_I is trained by MIL's objective (paper eq. 2) on the same network, and differs from MIL
only in sampling its actions from the MDN (``sample_actions``), so where a preset gives both
the same training settings the two trainings make the same weights: in the ``vision_cpu``
preset their ``model.safetensors`` and loss logs were byte-identical, seed by seed. This
stage writes pi_I's checkpoints (every seed, every snapshot) from MIL's: the same tensors,
the config a ``wtl_trial`` training writes. A preset binds pi_I's consumers to it only where
pi_I's settings are MIL's (stages.yaml); a pi_I tuned on its own is trained by
``train_policy``.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from pipeline.checkpoints import seed_paths, snapshot_paths
from pipeline.methods import method
from pipeline.registry import stage
from policies.factory import get_policy_class, load_policy

SOURCE, TARGET = method("mil"), method("wtl_trial")


@dataclass
class SamplingPolicyParams:
    pass  # everything comes from the MIL checkpoints


def as_trial_policy(mil):
    """A MIL policy as pi_I: the same weights and settings, its actions sampled."""
    cls = get_policy_class(TARGET.policy_type)
    names = {f.name for f in dataclasses.fields(cls.config_class) if f.init}
    settings = {f.name: getattr(mil.config, f.name) for f in dataclasses.fields(mil.config)}
    config = cls.config_class(**{k: v for k, v in settings.items() if k in names})
    config.sample_actions = True
    policy = cls(config)
    policy.load_state_dict(mil.state_dict(), strict=True)
    return policy.eval()


def _convert(source: Path, target: Path) -> None:
    as_trial_policy(load_policy(source, SOURCE.policy_type)).save_pretrained(target)


@stage("sampling_policy", params=SamplingPolicyParams, output="checkpoint", inputs=("policy",))
def sampling_policy(params: SamplingPolicyParams, ctx) -> None:
    source, out = Path(ctx.inputs["policy"]), Path(ctx.output)
    for seed, path in seed_paths(source).items():
        seed_out = out / f"seed_{seed}"
        _convert(path, seed_out)
        for step, snapshot in snapshot_paths(path).items():
            _convert(snapshot, seed_out / "snapshots" / f"step_{step:07d}")
        if (path / "train_log.csv").is_file():  # the loss log of the weights
            shutil.copy(path / "train_log.csv", seed_out / "train_log.csv")
    trained = source / "training.json"
    summary = json.loads(trained.read_text()) if trained.is_file() else {}
    summary = {**summary, "policy": TARGET.name, "weights_of": SOURCE.name}
    (out / "training.json").write_text(json.dumps(summary, indent=2) + "\n")
