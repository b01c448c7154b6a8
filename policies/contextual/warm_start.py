"""Starting a policy from another's weights where their networks share parts.

WTL's re-trial policy pi_II is pi_I's network with a trial embedding and the trial's success
added to the actor's input (``ContextualPolicy``: the actor reads [step, demo embedding, trial
embedding, success], in that order). Started from pi_I, pi_II takes every parameter the two
networks share, and the actor's first layer takes pi_I's columns for the inputs pi_I saw;
the columns of the inputs only pi_II sees start at zero, so before its first update pi_II acts
exactly as pi_I's deterministic self and learns from there what the trial adds.
"""

from __future__ import annotations

import torch
from torch import nn

ACTOR_INPUT = "actor.0.weight"  # the actor's first linear layer: (width, inputs)


def warm_start(policy: nn.Module, source: nn.Module) -> dict[str, str]:
    """Copy ``source``'s parameters into ``policy`` (in place); returns {name: how} for the
    parameters taken (``copied``, or ``leading columns`` for the actor's first layer).

    Every parameter of ``source`` must have a counterpart of the same shape in ``policy``
    (the actor's first layer: the same width and at least as many inputs); anything else is
    an error that names the parameter, since a partial copy would start from a network
    neither policy is. The normalisers' statistics are buffers, not parameters: each policy
    keeps its own (the training stages compute them the same way)."""
    own = dict(policy.named_parameters())
    taken: dict[str, str] = {}
    with torch.no_grad():
        for name, value in source.named_parameters():
            target = own.get(name)
            if target is None:
                raise ValueError(f"warm start: the policy has no parameter {name!r}")
            if target.shape == value.shape:
                target.copy_(value)
                taken[name] = "copied"
            elif (
                name == ACTOR_INPUT
                and target.shape[0] == value.shape[0]
                and target.shape[1] > value.shape[1]
            ):
                target.zero_()
                target[:, : value.shape[1]] = value
                taken[name] = "leading columns"
            else:
                raise ValueError(
                    f"warm start: parameter {name!r} is {tuple(value.shape)} in the source "
                    f"and {tuple(target.shape)} in the policy (different state dims, widths "
                    "or heads cannot be carried over)"
                )
    return taken
