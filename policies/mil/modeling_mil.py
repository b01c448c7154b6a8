"""Meta-imitation (contextual MIL): conditions on one demonstration, imitates another demo
of the same task (paper eq. 1-2); the same architecture as the WTL trial policy, no Phase II."""

from __future__ import annotations

from policies.contextual.modeling_contextual import ContextualPolicy
from policies.mil.configuration_mil import MILConfig


class MILPolicy(ContextualPolicy):
    config_class = MILConfig
    name = "wtl_mil"
