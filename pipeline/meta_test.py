"""The meta-test protocol (paper Algorithm 2), shared by the rollouts stage and `wtl eval`.

For every task: one demonstration; WTL's trial with pi_I conditioned on it (actions sampled);
then pi_II conditioned on the demo, the trial and its rewards. BC, MIL and the expert each run
the task once. All final episodes of a task (BC, MIL, WTL's re-trial, expert) start from the
same reset seed, so the methods face the same target layout; the trial gets its own seed.
Rollouts are batched: one env step and one policy call per time step for a whole batch.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import torch

from env.observations import split_observation
from pipeline.rollout import Episode, rollout_in_batches
from pipeline.seeds import small_seed, stream_rng, stream_seed
from pipeline.suites import Suite
from policies.contextual.configuration_contextual import IMAGE_SHAPE
from policies.contextual.context import demo_context, to_tensors, trial_context
from policies.contextual.episodes import PaddedEpisodes
from policies.contextual.modeling_contextual import ContextualPolicy

SINGLE_EPISODE_METHODS = ("bc", "mil", "mil_maml")  # one final episode, conditioned on the demo


@dataclass
class Demos:
    """One conditioning demonstration per task, and which task and dataset episode it is."""

    facts: list[dict]
    task_ids: np.ndarray
    source_episodes: np.ndarray  # episode index in the demos dataset (-1: recorded on the fly)
    episodes: PaddedEpisodes

    def __len__(self) -> int:
        return len(self.task_ids)

    def subset(self, index: np.ndarray) -> Demos:
        return Demos(
            [self.facts[i] for i in index],
            self.task_ids[index],
            self.source_episodes[index],
            self.episodes.subset(index),
        )


def demos_of(bank, tasks: Sequence, episodes: Sequence[int]) -> Demos:
    """``tasks``' demonstrations ``episodes`` (episode indices of ``bank``, one per task)."""
    index = np.asarray(episodes, dtype=np.int64)
    return Demos(
        [t.facts for t in tasks], np.array([t.task_id for t in tasks]), index, bank.subset(index)
    )


@dataclass(frozen=True)
class ProtocolSeeds:
    """Algorithm 2's seeds: per task the reset seeds of the final episodes and of the trial
    and the expert's habits; the torch seed of pi_I's action sampling."""

    final: list[int]
    trial: list[int]
    expert_style: list[int]
    actions: int


def protocol_seeds(
    seed: int,
    task_ids: Sequence[int],
    policy_seed: int = 0,
    snapshot_step: int | None = None,
    repeat: int = 0,
) -> ProtocolSeeds:
    """The meta-test's seed streams, or the learning curve's (``snapshot_step`` given):
    disjoint from each other and from every demonstration's and trial's (pipeline.seeds).
    ``repeat`` r > 0: the r-th further run of Algorithm 2 on each task; its keys carry r, one
    key longer than repeat 0's, so no two repeats share a seed (``stream_seed`` is
    one-to-one)."""
    tasks = [int(t) for t in task_ids]
    if snapshot_step is None:
        more = (repeat,) if repeat else ()
        return ProtocolSeeds(
            [stream_seed("meta_test_final", seed, t, *more) for t in tasks],
            [stream_seed("meta_test_trial", seed, t, *more) for t in tasks],
            [stream_seed("meta_test_style", seed, t, *more) for t in tasks],
            small_seed("meta_test_actions", seed, policy_seed, *more),
        )
    if repeat:
        raise ValueError("protocol_seeds: the learning curve is run once (repeat 0)")
    return ProtocolSeeds(
        [stream_seed("curve_final", seed, t) for t in tasks],
        [stream_seed("curve_trial", seed, t) for t in tasks],
        [stream_seed("meta_test_style", seed, t) for t in tasks],
        small_seed("curve_actions", seed, policy_seed, snapshot_step),
    )


@dataclass
class MetaTestResult:
    episodes: dict[str, list[Episode]] = field(default_factory=dict)  # method -> per task

    def returns(self, method: str) -> np.ndarray:
        return np.array([e.ret for e in self.episodes[method]])

    def successes(self, method: str) -> np.ndarray:
        return np.array([e.success for e in self.episodes[method]])


def pad_episodes(
    episodes: Sequence[Episode], policy_view: Callable | None = None
) -> PaddedEpisodes:
    """Rolled-out episodes as padded arrays (the camera views of image observations through
    the suite's ``policy_view``)."""
    lengths = np.array([e.length for e in episodes])
    horizon = int(lengths.max())

    def stack(get, tail, dtype=np.float32):
        out = np.zeros((len(episodes), horizon, *tail), dtype=dtype)
        for i, e in enumerate(episodes):
            out[i, : e.length] = get(e)
        return out

    width = split_observation(episodes[0].observations)[0].shape[-1]
    images = None
    if split_observation(episodes[0].observations)[1] is not None:
        images = stack(
            lambda e: policy_view(split_observation(e.observations)[1]), IMAGE_SHAPE, np.uint8
        )
    return PaddedEpisodes(
        states=stack(lambda e: split_observation(e.observations)[0], (width,)),
        actions=stack(lambda e: e.actions, episodes[0].actions.shape[1:]),
        rewards=stack(lambda e: e.rewards, ()),
        lengths=lengths,
        success=np.array([e.success for e in episodes]),
        images=images,
    )


def policy_act_fn(
    policy: ContextualPolicy,
    demos: PaddedEpisodes,
    index: np.ndarray,
    trials: PaddedEpisodes | None = None,
    sample: bool | None = None,
    policy_view: Callable | None = None,
) -> Callable[[np.ndarray, int], np.ndarray]:
    """The batch policy for episodes ``index``: context embedded once, then one call a step."""
    config, device = policy.config, next(policy.parameters()).device
    inputs = demo_context(config, demos.subset(index))
    if trials is not None:
        inputs.update(trial_context(config, trials.subset(index)))
    if not inputs:  # BC: no context
        context = torch.zeros(len(index), 0, device=device)
    else:
        with torch.no_grad():
            context = policy.embed_context(to_tensors(inputs, device))

    def act(obs: np.ndarray | dict, _step: int) -> np.ndarray:
        state, pixels = split_observation(obs)
        state = torch.as_tensor(state, dtype=torch.float32, device=device)
        images = None
        if config.uses_images:
            images = torch.as_tensor(policy_view(pixels), device=device)
        return policy.act(state, context, sample=sample, images=images).cpu().numpy()

    return act


def run_meta_test(
    suite: Suite,
    envs,
    demos: Demos,
    policies: dict[str, ContextualPolicy],
    seeds: ProtocolSeeds,
    include_expert: bool = True,
    on_batch: Callable[[int], None] | None = None,
    trials: PaddedEpisodes | None = None,
) -> MetaTestResult:
    """Algorithm 2 on every task of ``demos`` for the methods in ``policies`` (keys among bc,
    mil, mil_maml, wtl_trial, wtl). The re-trial policy (wtl) re-tries after the trial policy's
    trial, or after ``trials`` (e.g. the final pi_I's, for a pi_II snapshot)."""
    if "wtl" in policies and "wtl_trial" not in policies and trials is None:
        raise ValueError("the re-trial policy (wtl) needs the trial policy (wtl_trial) or trials")
    tasks = [suite.task_from_facts(f) for f in demos.facts]
    result = MetaTestResult()
    torch.manual_seed(seeds.actions)

    def run(method: str, make_act, reset_seeds: list[int]) -> None:
        result.episodes[method] = rollout_in_batches(
            envs, make_act, tasks, reset_seeds, suite.max_steps, on_batch, suite.info_keys
        )

    def act_fn(policy, trial_episodes=None):
        return lambda index: policy_act_fn(
            policy, demos.episodes, index, trial_episodes, policy_view=suite.policy_view
        )

    if include_expert:
        run(
            "expert",
            lambda index: suite.expert_policy(
                [tasks[i] for i in index], [seeds.expert_style[i] for i in index]
            ),
            seeds.final,
        )
    for method in SINGLE_EPISODE_METHODS:
        if method in policies:
            run(method, act_fn(policies[method]), seeds.final)
    if "wtl_trial" in policies:
        run("wtl_trial", act_fn(policies["wtl_trial"]), seeds.trial)
    if "wtl" in policies:
        if trials is None:
            trials = pad_episodes(result.episodes["wtl_trial"], suite.policy_view)
        run("wtl", act_fn(policies["wtl"], trials), seeds.final)
    return result


def record_demos(suite: Suite, envs, facts: list[dict], task_ids: np.ndarray, seed: int) -> Demos:
    """One fresh expert demonstration per task (for evaluating without a demos dataset),
    from the same seed streams as a demos stage's first demonstration."""
    keys = [(seed, int(t), 0) for t in task_ids]
    tasks = [
        suite.demonstration_task(f, 0, stream_rng("demonstrator", *k))
        for f, k in zip(facts, keys, strict=True)
    ]
    styles = [stream_seed("demo_style", *k, 0) for k in keys]
    episodes = rollout_in_batches(
        envs,
        lambda index: suite.expert_policy([tasks[i] for i in index], [styles[i] for i in index]),
        tasks,
        [stream_seed("demo", *k, 0) for k in keys],
        suite.max_steps,
        info_keys=suite.info_keys,
    )
    padded = pad_episodes(episodes, suite.policy_view)
    if suite.agent_action is not None:  # the demonstrator's body is not the agent's
        padded.demonstrator_actions = padded.actions.copy()
        for i, fact in enumerate(facts):
            agent = suite.task_from_facts(fact)
            padded.actions[i] = suite.agent_action(padded.actions[i], tasks[i], agent)
    return Demos(list(facts), np.asarray(task_ids), np.full(len(tasks), -1), padded)
