"""BC + SAC: SB3's SAC with the BC policy as its actor, on one gripper task."""

import tempfile

import numpy as np
import torch

from env.gripper.tasks import task_suite
from pipeline.bc_sac import SACSettings, finetune_on_task
from pipeline.stages.train_policy import action_bounds
from policies.factory import make_policy

ENV_ID = "wtl/Gripper-v0"


def _bc(state_dim: int = 30):
    torch.manual_seed(0)
    return make_policy(
        "wtl_bc",
        state_dim,
        7,
        head="mdn",
        mdn_components=3,
        hidden_dims=[32, 32],
        layer_norm=True,
        relative_action_dims=[0, 1, 2],
        **action_bounds(ENV_ID),
    )


def _state_dim() -> int:
    import gymnasium as gym

    import env  # noqa: F401

    return gym.make(ENV_ID).observation_space.shape[0]


def test_the_sac_actor_starts_as_the_bc_policy():
    import gymnasium as gym
    from stable_baselines3 import SAC

    from pipeline.bc_sac import BCSACPolicy, FixedTask

    _, task = task_suite()[0]
    bc = _bc(_state_dim())
    env = FixedTask(gym.make(ENV_ID), task)
    model = SAC(
        BCSACPolicy, env, policy_kwargs={"bc_policy": bc, "net_arch": {"pi": [], "qf": [16]}}
    )
    obs = np.stack([env.reset(seed=s)[0] for s in range(5)])
    sac_action, _ = model.predict(obs, deterministic=True)
    state = torch.as_tensor(obs, dtype=torch.float32)
    bc_action = bc.act(state, state.new_zeros(5, 0)).numpy()
    span = env.action_space.high - env.action_space.low
    # equal up to the squashing's edge (actions within 1e-3 of the box's bounds)
    assert np.abs(sac_action - bc_action).max() <= 1e-3 * span.max()
    # the BC network's weights are the actor's: SAC's actor optimiser updates them
    actor_params = {id(p) for p in model.actor.parameters()}
    assert all(id(p) in actor_params for p in bc.parameters())


def test_finetuning_counts_trials_and_updates_the_bc_weights(tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))  # where SB3's default logger makes a folder
    monkeypatch.setattr(tempfile, "tempdir", None)  # read TMPDIR again (restored after)
    _, task = task_suite()[0]
    bc = _bc(_state_dim())
    before = [p.detach().clone() for p in bc.parameters()]
    settings = SACSettings(batch_size=16, critic_hidden=(16,))
    out = finetune_on_task(bc, ENV_ID, task, [0, 1, 2], [0, 1], seed=0, settings=settings)
    assert sorted(out["success_at_budget"]) == [0, 1, 2]
    assert all(0.0 <= v <= 1.0 for v in out["success_at_budget"].values())
    assert len(out["training_episode_success"]) == 2  # stopped after the largest budget
    assert any(not torch.equal(a, b) for a, b in zip(before, bc.parameters(), strict=True))
    assert not list(tmp_path.iterdir())  # nothing written outside the stage's output


def test_critic_warmup_keeps_the_bc_actor_until_it_ends():
    _, task = task_suite()[0]
    bc = _bc(_state_dim())
    before = [p.detach().clone() for p in bc.parameters()]
    warm = SACSettings(batch_size=16, critic_hidden=(16,), critic_warmup_trials=2)
    finetune_on_task(bc, ENV_ID, task, [0, 2], [0], seed=0, settings=warm)
    assert all(torch.equal(a, b) for a, b in zip(before, bc.parameters(), strict=True))
    # one warm-up trial of two: the actor learns in the second
    warm = SACSettings(batch_size=16, critic_hidden=(16,), critic_warmup_trials=1)
    finetune_on_task(bc, ENV_ID, task, [0, 2], [0], seed=0, settings=warm)
    assert any(not torch.equal(a, b) for a, b in zip(before, bc.parameters(), strict=True))
