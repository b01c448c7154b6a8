"""Meta-training batches: one row per task, as the paper's objectives sample them.

- Imitation (eq. 1-2; MIL, pi_I, and BC which ignores the context): condition on one demo of a
  task, imitate the actions of a *different* demo of the same task at Algorithm 3's steps.
- Re-trial (eq. 3-4; pi_II): condition on a demo and the trial pi_I made with it, imitate a
  demo of the same task other than the conditioning one.
"""

from __future__ import annotations

import numpy as np

from pipeline.episode_bank import EpisodeBank
from policies.blocks.subsample import subsample_batch
from policies.contextual.configuration_contextual import ContextualPolicyConfig
from policies.contextual.context import demo_context, trial_context


def _target(
    bank: EpisodeBank, episodes: np.ndarray, size: int, rng, config: ContextualPolicyConfig
) -> dict[str, np.ndarray]:
    index = subsample_batch(bank.lengths[episodes], size, rng)
    rows = episodes[:, None]
    out = {"observation.state": bank.states[rows, index], "action": bank.actions[rows, index]}
    if config.uses_images:
        out[config.image_key] = _images(bank)[rows, index]
    return out


def _images(bank: EpisodeBank) -> np.ndarray:
    if bank.images is None:
        raise ValueError("a vision policy trains on camera views: load the bank with images")
    return bank.images


class ImitationSampler:
    """``target_steps``: imitation steps per target demo (Algorithm 3; default U, the
    context length). Fewer steps per task make a step cheaper for the same task diversity."""

    def __init__(
        self,
        bank: EpisodeBank,
        config: ContextualPolicyConfig,
        split: str = "meta_train",
        target_steps: int | None = None,
    ):
        self.bank, self.config = bank, config
        self.target_steps = target_steps or config.subsample_length
        demos = [t.episodes for t in bank.tasks_in(split) if len(t.episodes) >= 2]
        if not demos:
            raise ValueError(f"no {split} task has 2 demonstrations to meta-train on")
        width = min(len(d) for d in demos)
        self.demos = np.array([d[:width] for d in demos])  # (tasks, K)

    def sample(self, batch_tasks: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
        tasks = rng.integers(len(self.demos), size=batch_tasks)
        k = self.demos.shape[1]
        cond_k = rng.integers(k, size=batch_tasks)
        target_k = (cond_k + rng.integers(1, k, size=batch_tasks)) % k  # always a different demo
        cond, target = self.demos[tasks, cond_k], self.demos[tasks, target_k]
        batch = _target(self.bank, target, self.target_steps, rng, self.config)
        batch.update(demo_context(self.config, self.bank.subset(cond), rng))
        batch["_cond_episode"], batch["_target_episode"] = cond, target
        return batch


class RetrialSampler:
    def __init__(
        self,
        demos: EpisodeBank,
        trials: EpisodeBank,
        config: ContextualPolicyConfig,
        policy_seed: int,
        target_steps: int | None = None,
    ):
        self.demos, self.trials, self.config = demos, trials, config
        self.target_steps = target_steps or config.subsample_length
        mine = np.flatnonzero(trials.columns["policy_seed"] == policy_seed)
        if len(mine) == 0:
            raise ValueError(f"the trials dataset has no trials of policy seed {policy_seed}")
        episodes_of = {t.task_id: t.episodes for t in demos.tasks}
        self.trial_ids, self.targets = [], []
        for trial in mine:
            cond = int(trials.columns["cond_episode_index"][trial])
            others = [e for e in episodes_of[int(trials.columns["task_id"][trial])] if e != cond]
            if others:
                self.trial_ids.append(trial)
                self.targets.append(others)
        if not self.trial_ids:
            raise ValueError("no trial has a second demonstration of its task to imitate")
        self.trial_ids = np.array(self.trial_ids)

    def sample(self, batch_tasks: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
        pick = rng.integers(len(self.trial_ids), size=batch_tasks)
        trials = self.trial_ids[pick]
        target = np.array([self.targets[i][rng.integers(len(self.targets[i]))] for i in pick])
        cond = self.trials.columns["cond_episode_index"][trials].astype(np.int64)
        batch = _target(self.demos, target, self.target_steps, rng, self.config)
        batch.update(demo_context(self.config, self.demos.subset(cond), rng))
        batch.update(trial_context(self.config, self.trials.subset(trials), rng))
        batch["_cond_episode"], batch["_target_episode"] = cond, target
        return batch
