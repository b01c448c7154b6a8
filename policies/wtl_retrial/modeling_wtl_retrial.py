"""WTL Phase II policy pi_II: conditions on the demonstration, the trial and its rewards,
imitates another demonstration of the same task (paper eq. 3-4)."""

from __future__ import annotations

from policies.contextual.modeling_contextual import ContextualPolicy
from policies.wtl_retrial.configuration_wtl_retrial import WTLRetrialConfig


class WTLRetrialPolicy(ContextualPolicy):
    config_class = WTLRetrialConfig
    name = "wtl_retrial"
