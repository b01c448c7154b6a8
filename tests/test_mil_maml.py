"""The MAML meta-imitation policy: the inner step, meta-training, save/load."""

import numpy as np
import pytest
import torch

from policies.factory import load_policy, make_policy

STATS = {
    "observation.state": {"mean": [0.0] * 4, "std": [1.0] * 4},
    "action": {"mean": [0.0, 0.0], "std": [1.0, 1.0]},
}


def _toy_tasks(n, t, seed):
    """A task is a linear map from state to action: a demo shows it, the policy must infer it."""
    g = torch.Generator().manual_seed(seed)
    maps = torch.randn(n, 4, 2, generator=g)
    states = torch.randn(n, t, 4, generator=g)
    return states, states @ maps, maps


def test_the_inner_step_changes_the_weights_and_lowers_the_demo_loss():
    torch.manual_seed(0)
    policy = make_policy("wtl_mil_maml", 4, 2, STATS, inner_lr=0.05, two_head=False)
    states, actions, _ = _toy_tasks(8, 20, 0)
    before = policy.initial_weights()
    adapted = policy.adapt(states, actions)
    changed = [
        n for n, w in before.items() if not torch.allclose(adapted[n], w.expand_as(adapted[n]))
    ]
    assert "actor.0.weight" in changed and "bias_transform" in changed

    def demo_loss(weights):
        losses = []
        for i in range(8):
            one = {n: w[i] if w.dim() > before[n].dim() else w for n, w in weights.items()}
            losses.append(
                torch.func.functional_call(policy.network, one, (states[i], actions[i])).mean()
            )
        return torch.stack(losses)

    expanded = {n: w.expand(8, *w.shape) for n, w in before.items()}
    assert (demo_loss(adapted) < demo_loss(expanded)).all()
    # the inner gradient is clipped elementwise: the step is at most lr * clip
    tiny = make_policy("wtl_mil_maml", 4, 2, STATS, inner_lr=1.0, inner_grad_clip=1e-3)
    moved = tiny.adapt(states * 100, actions * 100)
    for n, w in tiny.initial_weights().items():
        assert (moved[n] - w).abs().max() <= 1e-3 + 1e-6


def test_meta_training_learns_to_adapt_through_the_outer_loss():
    torch.manual_seed(0)
    policy = make_policy("wtl_mil_maml", 4, 2, STATS, inner_lr=0.1, hidden_dims=[32])
    optimizer = torch.optim.Adam(policy.parameters(), lr=3e-3)
    first = None
    for step in range(150):
        states, actions, maps = _toy_tasks(16, 20, step)
        target_states = torch.randn(16, 10, 4, generator=torch.Generator().manual_seed(999 + step))
        batch = {
            "demo.observation.state": states,
            "demo.action": actions,
            "observation.state": target_states,
            "action": target_states @ maps,
        }
        loss, _ = policy(batch)
        optimizer.zero_grad()
        loss.backward()
        assert policy.network.inner_head.linear.weight.grad.abs().sum() > 0  # second order
        optimizer.step()
        first = float(loss.detach()) if first is None else first
    assert float(loss.detach()) < 0.7 * first


@pytest.mark.parametrize("head", ["mse", "mdn"])
def test_adapted_policy_round_trips_through_save_and_load(tmp_path, head):
    torch.manual_seed(0)
    policy = make_policy("wtl_mil_maml", 4, 2, STATS, head=head, relative_action_dims=[0])
    states, actions, _ = _toy_tasks(3, 20, 1)
    context = policy.embed_context({"demo.observation.state": states, "demo.action": actions})
    assert context.shape == (3, policy.context_dim)
    state = 0.1 * torch.randn(3, 4)
    policy.save_pretrained(tmp_path / "p")
    loaded = load_policy(tmp_path / "p", "wtl_mil_maml")
    again = loaded.embed_context({"demo.observation.state": states, "demo.action": actions})
    torch.testing.assert_close(context, again)
    torch.testing.assert_close(policy.act(state, context), loaded.act(state, again))
    # a different demo gives different weights, so different actions
    other = policy.embed_context({"demo.observation.state": states, "demo.action": -actions})
    assert not torch.allclose(policy.act(state, context), policy.act(state, other))
    assert np.isfinite(policy.act(state, context).numpy()).all()
