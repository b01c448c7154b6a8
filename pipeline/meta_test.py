"""The meta-test protocol (paper Algorithm 2), shared by the evaluate stage and `wtl eval`.

For every task: one demonstration; WTL's trial with pi_I conditioned on it (actions sampled);
then pi_II conditioned on the demo, the trial and its rewards. BC, MIL and the expert each run
the task once. All final episodes of a task (BC, MIL, WTL's re-trial, expert) start from the
same reset seed, so the methods face the same target layout; the trial gets its own seed.
Rollouts are batched: one env step and one policy call per time step for a whole batch.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from pipeline.episode_images import policy_view
from pipeline.rollout import Episode, episode_seed, rollout_in_batches
from pipeline.suites import Suite
from policies.contextual.configuration_contextual import IMAGE_SHAPE
from policies.contextual.context import demo_context, to_tensors, trial_context
from policies.contextual.modeling_contextual import ContextualPolicy

# the rollouts datasets' `method` values (append only: stored indices must keep their meaning)
METHODS = ("bc", "mil", "wtl_trial", "wtl", "expert", "mil_maml")
PHASES = ("single", "trial", "retrial")
PHASE_OF = {
    "bc": "single",
    "mil": "single",
    "mil_maml": "single",
    "expert": "single",
    "wtl_trial": "trial",
    "wtl": "retrial",
}


@dataclass
class Demos:
    """One conditioning demonstration per meta-test task (padded arrays)."""

    facts: list[dict]
    task_ids: np.ndarray
    states: np.ndarray
    lengths: np.ndarray
    source_episodes: np.ndarray  # episode index in the demos dataset (-1: recorded on the fly)
    images: np.ndarray | None = None  # (N, T, 3, 100, 100) camera views, for vision policies
    actions: np.ndarray | None = None  # (N, T, A) the demos' actions (MAML adapts on them)

    def __len__(self) -> int:
        return len(self.task_ids)

    def subset(self, index: np.ndarray) -> Demos:
        return Demos(
            [self.facts[i] for i in index],
            self.task_ids[index],
            self.states[index],
            self.lengths[index],
            self.source_episodes[index],
            None if self.images is None else self.images[index],
            None if self.actions is None else self.actions[index],
        )


@dataclass
class MetaTestResult:
    episodes: dict[str, list[Episode]] = field(default_factory=dict)  # method -> per task

    def returns(self, method: str) -> np.ndarray:
        return np.array([e.ret for e in self.episodes[method]])

    def successes(self, method: str) -> np.ndarray:
        return np.array([e.success for e in self.episodes[method]])


def pad_episodes(episodes: Sequence[Episode]) -> dict[str, np.ndarray]:
    """Episodes as padded arrays (states, actions, rewards, lengths, success, and the camera
    views of image observations, else None)."""
    lengths = np.array([e.length for e in episodes])
    horizon = int(lengths.max())

    def stack(get, tail, dtype=np.float32):
        out = np.zeros((len(episodes), horizon, *tail), dtype=dtype)
        for i, e in enumerate(episodes):
            out[i, : e.length] = get(e)
        return out

    images = None
    if isinstance(episodes[0].observations, dict):
        images = stack(lambda e: policy_view(e.observations["pixels"]), IMAGE_SHAPE, np.uint8)
    return {
        "images": images,
        "states": stack(lambda e: observed_state(e.observations), (state_width(episodes[0]),)),
        "actions": stack(lambda e: e.actions, episodes[0].actions.shape[1:]),
        "rewards": stack(lambda e: e.rewards, ()),
        "lengths": lengths,
        "success": np.array([e.success for e in episodes]),
    }


def observed_state(observations: np.ndarray | dict) -> np.ndarray:
    """The state part of (batched) observations: image observations carry the env's full
    state beside the pixels, which is what datasets store as ``observation.state``."""
    if isinstance(observations, dict):
        return observations["environment_state"]
    return observations


def state_width(episode: Episode) -> int:
    return observed_state(episode.observations).shape[-1]


def final_episode_seed(seed: int, task_id: int) -> int:
    """The reset seed of a task's final episode (BC, MIL, expert, WTL re-trial) in Algorithm 2."""
    return episode_seed(seed, int(task_id), 1)


def policy_act_fn(
    policy: ContextualPolicy,
    demos: Demos,
    index: np.ndarray,
    trials: dict[str, np.ndarray] | None = None,
    sample: bool | None = None,
) -> Callable[[np.ndarray, int], np.ndarray]:
    """The batch policy for episodes ``index``: context embedded once, then one call a step."""
    config, device = policy.config, next(policy.parameters()).device
    demo_images = None if demos.images is None else demos.images[index]
    demo_actions = None if demos.actions is None else demos.actions[index]
    inputs = demo_context(
        config, demos.states[index], demos.lengths[index], None, demo_images, demo_actions
    )
    if trials is not None:
        inputs.update(
            trial_context(
                config,
                trials["states"][index],
                trials["actions"][index],
                trials["rewards"][index],
                trials["lengths"][index],
                trials["success"][index],
                None,
                images=None if trials["images"] is None else trials["images"][index],
            )
        )
    if not inputs:  # BC: no context
        context = torch.zeros(len(index), 0, device=device)
    else:
        with torch.no_grad():
            context = policy.embed_context(to_tensors(inputs, device))

    def act(obs: np.ndarray | dict, _step: int) -> np.ndarray:
        state = torch.as_tensor(observed_state(obs), dtype=torch.float32, device=device)
        images = None
        if config.uses_images:
            images = torch.as_tensor(policy_view(obs["pixels"]), device=device)
        return policy.act(state, context, sample=sample, images=images).cpu().numpy()

    return act


def run_meta_test(
    suite: Suite,
    envs,
    demos: Demos,
    policies: dict[str, ContextualPolicy],
    seed: int,
    include_expert: bool = True,
    on_batch: Callable[[int], None] | None = None,
) -> MetaTestResult:
    """Algorithm 2 on every task of ``demos`` for the methods in ``policies``
    (keys among bc, mil, mil_maml, wtl_trial, wtl; wtl needs wtl_trial)."""
    if "wtl" in policies and "wtl_trial" not in policies:
        raise ValueError("the re-trial policy (wtl) needs the trial policy (wtl_trial)")
    tasks = [suite.task_from_facts(f) for f in demos.facts]
    final_seeds = [final_episode_seed(seed, t) for t in demos.task_ids]
    trial_seeds = [episode_seed(seed, int(t), 2) for t in demos.task_ids]
    result = MetaTestResult()
    torch.manual_seed(seed)

    def run(method: str, make_act, seeds: list[int]) -> None:
        result.episodes[method] = rollout_in_batches(
            envs, make_act, tasks, seeds, suite.max_steps, on_batch, suite.info_keys
        )

    if include_expert:
        expert = suite.make_expert(seed)
        run("expert", lambda index: expert.batch_policy([tasks[i] for i in index]), final_seeds)
    for method in ("bc", "mil", "mil_maml"):
        if method in policies:
            run(
                method,
                lambda index, p=policies[method]: policy_act_fn(p, demos, index),
                final_seeds,
            )
    if "wtl_trial" in policies:
        run(
            "wtl_trial",
            lambda index: policy_act_fn(policies["wtl_trial"], demos, index),
            trial_seeds,
        )
    if "wtl" in policies:
        trials = pad_episodes(result.episodes["wtl_trial"])
        run("wtl", lambda index: policy_act_fn(policies["wtl"], demos, index, trials), final_seeds)
    return result


def record_demos(suite: Suite, envs, facts: list[dict], task_ids: np.ndarray, seed: int) -> Demos:
    """One fresh expert demonstration per task (for evaluating without a demos dataset)."""
    tasks = [suite.demonstration_task(f, 0) for f in facts]
    expert = suite.make_expert(seed)
    episodes = rollout_in_batches(
        envs,
        lambda index: expert.batch_policy([tasks[i] for i in index]),
        tasks,
        [episode_seed(seed, int(t), 0) for t in task_ids],
        suite.max_steps,
        info_keys=suite.info_keys,
    )
    padded = pad_episodes(episodes)
    return Demos(
        list(facts),
        np.asarray(task_ids),
        padded["states"],
        padded["lengths"],
        np.full(len(tasks), -1),
        padded["images"],
        padded["actions"],
    )


def mean_ci95(values: np.ndarray) -> tuple[float, tuple[float, float]]:
    """Mean and a normal-approximation 95% interval (1.96 standard errors)."""
    values = np.asarray(values, dtype=np.float64)
    mean = float(values.mean())
    if len(values) < 2:
        return mean, (mean, mean)
    half = 1.96 * float(values.std(ddof=1)) / np.sqrt(len(values))
    return mean, (mean - half, mean + half)


def summary(values: np.ndarray, metric: str, n_tasks: int, n_seeds: int, **extra: Any) -> dict:
    mean, (lo, hi) = mean_ci95(values)
    if metric == "success_rate":  # a rate's interval stays within [0, 1]
        lo, hi = max(lo, 0.0), min(hi, 1.0)
    return {
        "metric": metric,
        "mean": mean,
        "ci95": [lo, hi],
        "n_tasks": n_tasks,
        "n_seeds": n_seeds,
        **extra,
    }
