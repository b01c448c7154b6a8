"""The one place that maps policy type names to classes (as LeRobot's own factory does)."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
from functools import cache
from pathlib import Path

from lerobot.configs import PreTrainedConfig

from policies.bc.modeling_bc import BCPolicy
from policies.contextual.configuration_contextual import (
    ContextualPolicyConfig,
    state_action_features,
)
from policies.contextual.modeling_contextual import ContextualPolicy
from policies.mil.modeling_mil import MILPolicy
from policies.mil_maml.modeling_mil_maml import MAMLMILPolicy
from policies.wtl_retrial.modeling_wtl_retrial import WTLRetrialPolicy
from policies.wtl_trial.modeling_wtl_trial import WTLTrialPolicy

POLICY_CLASSES: dict[str, type[ContextualPolicy]] = {
    cls.name: cls for cls in (BCPolicy, MILPolicy, MAMLMILPolicy, WTLTrialPolicy, WTLRetrialPolicy)
}


class PolicyLoadError(ValueError):
    pass


def get_policy_class(policy_type: str) -> type[ContextualPolicy]:
    if policy_type not in POLICY_CLASSES:
        raise PolicyLoadError(
            f"unknown policy type {policy_type!r}; known: {sorted(POLICY_CLASSES)}"
        )
    return POLICY_CLASSES[policy_type]


@cache
def user_config_fields(policy_type: str) -> frozenset[str]:
    """The config fields of a policy type that its own architecture defines (not LeRobot's
    ``PreTrainedConfig`` fields such as device or features)."""
    config_class = get_policy_class(policy_type).config_class
    base = {f.name for f in dataclasses.fields(PreTrainedConfig)}
    return frozenset(f.name for f in dataclasses.fields(config_class) if f.name not in base)


def make_policy(
    policy_type: str,
    state_dim: int,
    action_dim: int,
    dataset_stats: dict | None = None,
    device: str = "cpu",
    **overrides,
) -> ContextualPolicy:
    cls = get_policy_class(policy_type)
    features = state_action_features(state_dim, action_dim, overrides.get("image_key", ""))
    config: ContextualPolicyConfig = cls.config_class(device=device, **features, **overrides)
    return cls(config, dataset_stats=dataset_stats).to(device)


def checkpoint_type(path: Path) -> str:
    """The policy type a checkpoint dir declares, with a clear error when it is not one."""
    path = Path(path)
    config_file = path / "config.json"
    if not path.is_dir() or not config_file.is_file():
        raise PolicyLoadError(f"{path}: not a policy checkpoint (no config.json)")
    if not (path / "model.safetensors").is_file():
        raise PolicyLoadError(f"{path}: not a policy checkpoint (no model.safetensors)")
    try:
        return json.loads(config_file.read_text())["type"]
    except (json.JSONDecodeError, KeyError) as err:
        raise PolicyLoadError(f"{config_file}: no policy 'type' ({err})") from None


def _checked_type(path: Path, expected: str | tuple[str, ...] | None) -> str:
    policy_type = checkpoint_type(path)
    if expected is not None:
        wanted = (expected,) if isinstance(expected, str) else expected
        if policy_type not in wanted:
            raise PolicyLoadError(
                f"{path}: checkpoint of a {policy_type!r} policy, expected {' or '.join(wanted)}"
            )
    return policy_type


def load_policy_config(
    path: Path, expected: str | tuple[str, ...] | None = None
) -> ContextualPolicyConfig:
    """A checkpoint's config alone (its config.json; the weights are not read)."""
    config_class = get_policy_class(_checked_type(path, expected)).config_class
    try:
        return config_class.from_pretrained(str(path))
    except (OSError, ValueError) as err:
        raise PolicyLoadError(f"{path}: cannot read the checkpoint's config: {err}") from None


def load_policy(
    path: Path, expected: str | tuple[str, ...] | None = None, device: str | None = None
) -> ContextualPolicy:
    """``from_pretrained`` with our checks: a checkpoint, of the expected type(s)."""
    cls = get_policy_class(_checked_type(path, expected))
    kwargs = {"device": device} if device else {}
    from safetensors import SafetensorError

    try:
        with contextlib.redirect_stdout(io.StringIO()):  # lerobot prints "Loading weights..."
            policy = cls.from_pretrained(str(path), strict=True, **kwargs)
    except (SafetensorError, OSError, RuntimeError, ValueError) as err:  # truncated, corrupt
        raise PolicyLoadError(f"{path}: cannot load the checkpoint: {err}") from None
    policy.eval()
    return policy
