"""Behaviour cloning: the actor alone, conditioned on nothing (the paper's BC baseline)."""

from __future__ import annotations

from policies.bc.configuration_bc import BCConfig
from policies.contextual.modeling_contextual import ContextualPolicy


class BCPolicy(ContextualPolicy):
    config_class = BCConfig
    name = "wtl_bc"
