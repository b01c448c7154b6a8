"""Policies: save/load round trips, the paper's objectives, the building blocks."""

import math

import numpy as np
import pytest
import torch

from pipeline.episode_bank import load_episode_bank
from pipeline.meta_batches import ImitationSampler
from policies.blocks.heads import MDNHead, mixture_log_prob
from policies.blocks.subsample import subsample_batch, subsample_indices
from policies.contextual.context import to_tensors
from policies.factory import PolicyLoadError, load_policy, load_policy_config, make_policy

STATS = {
    "observation.state": {"mean": [0.1] * 12, "std": [2.0] * 12},
    "action": {"mean": [0.0, 0.1], "std": [0.5, 0.4]},
}


def _batch(b=4, t=40, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        "observation.state": torch.randn(b, t, 12, generator=g),
        "action": torch.randn(b, t, 2, generator=g),
        "demo.observation.state": torch.randn(b, 1, 12, generator=g),
        "trial.observation.state": torch.randn(b, 50, 12, generator=g),
        "trial.action": torch.randn(b, 50, 2, generator=g),
        "trial.reward": -torch.rand(b, 50, generator=g),
        "trial.mask": torch.ones(b, 50, dtype=torch.bool),
    }


@pytest.mark.parametrize("method", ["wtl_bc", "wtl_mil", "wtl_trial", "wtl_retrial"])
def test_save_load_round_trip_gives_identical_outputs(tmp_path, method):
    policy = make_policy(method, 12, 2, STATS)
    batch = _batch()
    loss, _ = policy(batch)
    loss.backward()  # a trained-looking policy: weights are what they are, buffers matter
    policy.save_pretrained(tmp_path)
    assert (tmp_path / "config.json").is_file() and (tmp_path / "model.safetensors").is_file()
    loaded = load_policy(tmp_path, method)
    assert type(loaded) is type(policy) and loaded.config.type == policy.config.type
    state = batch["observation.state"][:, 0]
    with torch.no_grad():
        a = policy.act(state, policy.embed_context(batch), sample=False)
        b = loaded.act(state, loaded.embed_context(batch), sample=False)
        assert torch.equal(a, b)
        assert torch.equal(policy(batch)[0], loaded(batch)[0])
    torch.testing.assert_close(loaded.normalize_action.std, torch.tensor([0.5, 0.4]))


def test_loading_the_wrong_type_or_a_non_checkpoint_is_a_clear_error(tmp_path):
    make_policy("wtl_mil", 12, 2, STATS).save_pretrained(tmp_path / "mil")
    with pytest.raises(
        PolicyLoadError, match="checkpoint of a 'wtl_mil' policy, expected wtl_retrial"
    ):
        load_policy(tmp_path / "mil", "wtl_retrial")
    (tmp_path / "empty").mkdir()
    with pytest.raises(PolicyLoadError, match="not a policy checkpoint"):
        load_policy(tmp_path / "empty")
    with pytest.raises(PolicyLoadError, match="expected wtl_retrial"):
        load_policy_config(tmp_path / "mil", "wtl_retrial")


def test_a_checkpoints_config_reads_without_its_weights(tmp_path):
    make_policy("wtl_mil", 12, 2, STATS, hidden_dims=[24]).save_pretrained(tmp_path)
    (tmp_path / "model.safetensors").write_bytes(b"truncated")  # the weights are not read
    config = load_policy_config(tmp_path, "wtl_mil")
    assert config.type == "wtl_mil" and list(config.hidden_dims) == [24]
    assert not config.uses_images
    with pytest.raises(PolicyLoadError, match="cannot load the checkpoint"):
        load_policy(tmp_path)


def test_trial_policy_samples_and_others_are_deterministic():
    batch = _batch()
    state = batch["observation.state"][:, 0]
    trial = make_policy("wtl_trial", 12, 2, STATS)
    context = trial.embed_context(batch)
    assert not torch.equal(trial.act(state, context), trial.act(state, context))
    mil = make_policy("wtl_mil", 12, 2, STATS)
    context = mil.embed_context(batch)
    assert torch.equal(mil.act(state, context), mil.act(state, context))


GRIPPER_RETRIAL = {  # the gripper pi_II: temporal-conv embeddings of demo and trial, MDN
    "head": "mdn",
    "demo_embedding": "temporal_conv",
    "trial_embedding": "temporal_conv",
    "use_trial_success": True,
}


@pytest.mark.parametrize(
    "overrides",
    [{}, GRIPPER_RETRIAL, {**GRIPPER_RETRIAL, "trial_conv_demo": "steps"}],
    ids=["mean", "temporal_conv", "temporal_conv_demo_steps"],
)
def test_retrial_action_depends_on_the_trial_and_its_rewards(overrides):
    policy = make_policy("wtl_retrial", 12, 2, STATS, **overrides)
    batch = _batch()
    if overrides:  # Algorithm 3 episodes: 40 steps each
        batch = {k: v[:, :40] if v.dim() > 1 else v for k, v in batch.items()}
        batch["demo.observation.state"] = torch.randn(4, 40, 12)
        batch["trial.success"] = torch.tensor([1.0, -1.0, 1.0, -1.0])
    state = batch["observation.state"][:, 0]
    base = policy.act(state, policy.embed_context(batch))
    flipped = dict(batch, **{"trial.reward": -1.0 - batch["trial.reward"]})
    assert not torch.allclose(base, policy.act(state, policy.embed_context(flipped)))
    mil = make_policy("wtl_mil", 12, 2, STATS)
    assert torch.equal(mil.embed_context(batch), mil.embed_context(flipped))


def test_temporal_conv_trial_embedding_sees_success_and_demo_at_every_step():
    """The original code's re-trial embedding: the conv runs over [trial step, reward,
    success, demo embedding], so its output (not only the actor's success input) moves
    with the trial's success and with the demo."""
    policy = make_policy("wtl_retrial", 12, 2, STATS, **GRIPPER_RETRIAL)
    g = torch.Generator().manual_seed(3)
    batch = {
        "demo.observation.state": torch.randn(4, 40, 12, generator=g),
        "trial.observation.state": torch.randn(4, 40, 12, generator=g),
        "trial.action": torch.randn(4, 40, 2, generator=g),
        "trial.reward": torch.zeros(4, 40),
        "trial.success": torch.tensor([1.0, -1.0, 1.0, -1.0]),
    }
    width = policy.config.embedding_dim

    def trial_part(b):  # context = [demo embedding, trial embedding, success]
        return policy.embed_context(b)[:, width : 2 * width]

    base = trial_part(batch)
    flipped = trial_part(dict(batch, **{"trial.success": -batch["trial.success"]}))
    other_demo = trial_part(dict(batch, **{"demo.observation.state": torch.randn(4, 40, 12)}))
    assert not torch.allclose(base, flipped) and not torch.allclose(base, other_demo)
    conv_in = policy.trial_embedding.conv[0].in_channels
    assert conv_in == 12 + 1 + 1 + width  # trial state, reward, success, demo embedding


def test_relative_action_dims_predict_offsets_from_the_state():
    stats = dict(STATS, **{"action.relative_to_state": {"mean": [0.0, 0.1], "std": [0.1, 0.4]}})
    policy = make_policy("wtl_mil", 12, 2, stats, relative_action_dims=[0])
    state, action = torch.randn(6, 12), torch.randn(6, 2)
    head = policy._head_action(action, state)
    # dim 0 is the offset from state dim 0, normalised by the offsets' stats
    torch.testing.assert_close(head[:, 0], (action[:, 0] - state[:, 0]) / 0.1)
    torch.testing.assert_close(head[:, 1], (action[:, 1] - 0.1) / 0.4)
    torch.testing.assert_close(policy._world_action(head, state), action)
    # so the same network output is an action that moves with the hand
    context = policy.embed_context({"demo.observation.state": torch.randn(6, 1, 12)})
    state = 0.1 * state  # inside the action bounds (act clamps to them)
    moved = state.clone()
    moved[:, 0] += 0.5
    with torch.no_grad():
        policy.normalize_state.std.fill_(1e6)  # make the features blind to the move
    shift = policy.act(moved, context) - policy.act(state, context)
    torch.testing.assert_close(shift[:, 0], torch.full((6,), 0.5), atol=1e-4, rtol=0)
    with pytest.raises(ValueError, match="relative_action_dims"):
        make_policy("wtl_mil", 12, 2, stats, relative_action_dims=[5])


def test_bc_ignores_the_demo():
    policy = make_policy("wtl_bc", 12, 2, STATS)
    a, b = _batch(seed=1), _batch(seed=1)
    b["demo.observation.state"] = b["demo.observation.state"] + 5
    assert torch.equal(policy(a)[0], policy(b)[0])


def test_gaussian_loss_is_the_negative_log_likelihood():
    policy = make_policy("wtl_trial", 12, 2, STATS)
    batch = {k: v[:1, :3] for k, v in _batch().items() if k != "trial.mask"}
    loss, _ = policy(batch)
    features = policy._features(batch["observation.state"], policy.embed_context(batch))
    mean = policy.head.mean(features)
    std = policy.head.log_std.exp()
    target = policy.normalize_action(batch["action"])
    dist = torch.distributions.Normal(mean, std)
    torch.testing.assert_close(loss, -dist.log_prob(target).sum(-1).mean())


def test_mdn_log_likelihood_matches_a_hand_computed_mixture():
    logits = torch.tensor([[0.0, math.log(3.0)]])  # weights 1/4, 3/4
    means = torch.tensor([[[0.0, 0.0], [1.0, -1.0]]])
    scales = torch.tensor([[[1.0, 1.0], [0.5, 2.0]]])
    x = torch.tensor([[0.5, -0.5]])

    def normal(v, m, s):
        return math.exp(-0.5 * ((v - m) / s) ** 2) / (s * math.sqrt(2 * math.pi))

    expected = math.log(
        0.25 * normal(0.5, 0, 1) * normal(-0.5, 0, 1)
        + 0.75 * normal(0.5, 1, 0.5) * normal(-0.5, -1, 2)
    )
    assert mixture_log_prob(logits, means, scales, x).item() == pytest.approx(expected, rel=1e-6)
    head = MDNHead(4, 2, components=3)
    features = torch.randn(5, 4)
    action = head.act(features)  # deterministic: the mean of the most probable component
    logits, means, _ = head.mixture(features)
    best = means[torch.arange(5), logits.argmax(-1)]
    torch.testing.assert_close(action, best)


def test_subsampling_keeps_first_and_last_and_sorts():
    rng = np.random.default_rng(0)
    for length in [3, 10, 50, 200]:
        index = subsample_indices(length, 40, rng)
        assert len(index) == 40 and index[0] == 0 and index[-1] == length - 1
        assert np.all(np.diff(index) >= 0)
        assert np.all((index[1:-1] >= 1) & (index[1:-1] <= length - 2))
    # test time: the original code's choice where it shows every step (T <= U)...
    np.testing.assert_array_equal(subsample_indices(7, 40), np.sort(np.arange(40) % 7))
    np.testing.assert_array_equal(subsample_indices(40, 40), np.arange(40))
    # ... and for longer episodes evenly spaced, keeping the first and the last step
    for length in (41, 50, 200):
        index = subsample_indices(length, 40)
        assert index[0] == 0 and index[-1] == length - 1 and len(set(index)) == 40
        assert np.all(np.diff(index) >= 1) and np.ptp(np.diff(index)) <= 1 + (length > 80)
    test_time = subsample_batch(np.array([50, 5, 41]), 40)
    assert (test_time[:, 0] == 0).all() and (test_time[:, -1] == [49, 4, 40]).all()
    batch = subsample_batch(np.array([50, 5, 12]), 40, rng)
    assert (batch[:, 0] == 0).all() and (batch[:, -1] == [49, 4, 11]).all()
    assert (np.diff(batch, axis=1) >= 0).all()


def test_imitation_target_demo_differs_from_the_conditioning_demo(smoke_demos):
    _, _, root = smoke_demos
    bank = load_episode_bank(root, extra=("task_id",))
    config = make_policy("wtl_mil", 12, 2, STATS).config
    sampler = ImitationSampler(bank, config)
    batch = sampler.sample(256, np.random.default_rng(0))
    cond, target = batch["_cond_episode"], batch["_target_episode"]
    assert (cond != target).all()
    assert (bank.columns["task_id"][cond] == bank.columns["task_id"][target]).all()
    train_ids = {t.task_id for t in bank.tasks_in("meta_train")}
    assert set(bank.columns["task_id"][cond]) <= train_ids
    # the conditioning input is the cond demo's last state, the targets the other demo's
    np.testing.assert_array_equal(
        batch["demo.observation.state"][:, 0], bank.states[cond, bank.lengths[cond] - 1]
    )
    assert batch["observation.state"].shape == (256, 40, 12)
    loss, _ = make_policy("wtl_mil", 12, 2, STATS)(to_tensors(batch, "cpu"))
    assert torch.isfinite(loss)


def test_vision_policy_sees_the_image_and_only_its_state_dims():
    stats = {
        "observation.state": {"mean": [0.1] * 12, "std": [2.0] * 12},
        "action": {"mean": [0.0, 0.1], "std": [0.5, 0.4]},
    }
    policy = make_policy(
        "wtl_mil",
        12,
        2,
        stats,
        image_key="observation.images.scene",
        state_dims=[0, 1, 2],
        demo_embedding="temporal_conv",
        subsample_length=20,
        keypoints=4,
    )
    assert policy.normalize_state.mean.shape == (3,)
    assert policy.frame_encoder is not policy.episode_encoder
    g = torch.Generator().manual_seed(0)
    images = torch.randint(0, 256, (3, 3, 100, 100), dtype=torch.uint8, generator=g)
    demo = {
        "demo.observation.state": torch.randn(3, 20, 12, generator=g),
        "demo.observation.images.scene": torch.randint(
            0, 256, (3, 20, 3, 100, 100), dtype=torch.uint8, generator=g
        ),
    }
    state = 0.1 * torch.randn(3, 12, generator=g)
    context = policy.embed_context(demo)
    base = policy.act(state, context, images=images)
    assert not torch.allclose(base, policy.act(state, context, images=255 - images))
    hidden = state.clone()
    hidden[:, 5:] += 1.0  # dims the policy does not see
    torch.testing.assert_close(base, policy.act(hidden, context, images=images))
    # uint8 and [0, 1] float views are the same input
    torch.testing.assert_close(base, policy.act(state, context, images=images.float() / 255))
    other = dict(
        demo, **{"demo.observation.images.scene": 255 - demo["demo.observation.images.scene"]}
    )
    assert not torch.allclose(context, policy.embed_context(other))


def test_spatial_softmax_finds_the_peak_and_the_encoder_learns():
    from policies.blocks.vision import SpatialSoftmax, VisionEncoder

    maps = torch.zeros(1, 2, 11, 21)
    maps[0, 0, 0, 20] = 50.0  # top right
    maps[0, 1, 5, 10] = 50.0  # centre
    keypoints = SpatialSoftmax()(maps).reshape(2, 2)
    torch.testing.assert_close(
        keypoints, torch.tensor([[1.0, -1.0], [0.0, 0.0]]), atol=1e-4, rtol=0
    )
    encoder = VisionEncoder(keypoints=8)
    images = torch.rand(4, 3, 100, 100, requires_grad=True)
    out = encoder(images)
    assert out.shape == (4, 16) and out.abs().max() <= 1
    out.sum().backward()
    assert all(p.grad is not None for p in encoder.parameters() if p.requires_grad)


def test_warm_started_retrial_policy_acts_as_its_source_until_it_learns():
    """pi_II started from a pi_I / MIL network: every shared parameter copied, the actor's
    inputs for the trial at zero, so its deterministic action is the source's whatever the
    trial was; a network that does not fit is an error naming the parameter."""
    from policies.contextual.warm_start import ACTOR_INPUT, warm_start

    gripper_mil = {"head": "mdn", "demo_embedding": "temporal_conv"}
    source = make_policy("wtl_mil", 12, 2, STATS, **gripper_mil)
    retrial = make_policy("wtl_retrial", 12, 2, STATS, **GRIPPER_RETRIAL)
    batch = {k: v[:, :40] for k, v in _batch().items() if v.dim() > 1}
    batch["demo.observation.state"] = torch.randn(4, 40, 12)
    batch["trial.success"] = torch.tensor([1.0, -1.0, 1.0, -1.0])
    state = batch["observation.state"][:, 0]

    def actions(policy, b):
        return policy.act(state, policy.embed_context(b), sample=False)

    assert not torch.allclose(actions(retrial, batch), actions(source, batch))
    taken = warm_start(retrial, source)
    assert taken[ACTOR_INPUT] == "leading columns"
    assert set(taken) == {name for name, _ in source.named_parameters()}
    assert {how for name, how in taken.items() if name != ACTOR_INPUT} == {"copied"}
    flipped = dict(batch, **{"trial.success": -batch["trial.success"]})
    torch.testing.assert_close(actions(retrial, batch), actions(source, batch))
    torch.testing.assert_close(actions(retrial, flipped), actions(source, batch))
    # the trial's inputs are live: one update moves them off zero
    loss, _ = retrial(dict(batch, action=batch["action"]))
    loss.backward()
    width = source.actor[0].weight.shape[1]
    assert retrial.actor[0].weight.grad[:, width:].abs().sum() > 0

    wider = make_policy("wtl_retrial", 12, 2, STATS, **GRIPPER_RETRIAL, hidden_dims=[64, 64])
    with pytest.raises(ValueError, match=r"parameter 'actor\.0\.weight' is"):
        warm_start(wider, source)
    with pytest.raises(ValueError, match="the policy has no parameter 'demo_embedding"):
        warm_start(make_policy("wtl_retrial", 12, 2, STATS), source)
