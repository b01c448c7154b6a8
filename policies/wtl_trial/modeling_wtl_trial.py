"""WTL Phase I policy pi_I: conditions on the demonstration and samples its actions, so its
trials explore by posterior sampling (paper eq. 1-2; Gaussian head on the reacher)."""

from __future__ import annotations

from policies.contextual.modeling_contextual import ContextualPolicy
from policies.wtl_trial.configuration_wtl_trial import WTLTrialConfig


class WTLTrialPolicy(ContextualPolicy):
    config_class = WTLTrialConfig
    name = "wtl_trial"
