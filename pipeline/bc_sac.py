"""BC + SAC (paper section 4.2, Table 1, appendix C.4): fine-tune a BC actor on one task with
Stable-Baselines3's soft actor-critic, counting the task's episodes.

SB3 does the RL (replay buffer, twin critics, entropy tuning, updates); what is ours is the
actor: the pre-trained BC policy, whose deterministic action (the MDN's most probable mean,
in world units) becomes the mean of SAC's tanh-squashed Gaussian, with a learned
state-dependent log-std beside it. Fine-tuning updates the BC network's own weights.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.sac.policies import Actor, SACPolicy
from torch import Tensor, nn

from pipeline.typecheck import Above, AtMost, Count, Device, Positive
from policies.contextual.modeling_contextual import ContextualPolicy

_EDGE = 1e-3  # keep squashed BC actions inside (-1, 1), where atanh is finite


class FixedTask(gym.Wrapper):
    """Every reset is an episode of ``task`` (a fresh layout each time, from the env's rng)."""

    def __init__(self, env: gym.Env, task):
        super().__init__(env)
        self.task = task

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        return self.env.reset(seed=seed, options={**(options or {}), "task": self.task})


class BCActor(Actor):
    """SAC's actor with the BC policy as its mean. ``bc`` is set right after construction
    (SB3 builds actors from keyword arguments it owns)."""

    bc: ContextualPolicy

    def attach(self, bc: ContextualPolicy, log_std_init: float) -> None:
        self.bc = bc
        low = torch.as_tensor(self.action_space.low, dtype=torch.float32)
        high = torch.as_tensor(self.action_space.high, dtype=torch.float32)
        self.register_buffer("action_low", low)
        self.register_buffer("action_high", high)
        self.log_std = nn.Linear(bc.feature_width, low.numel())
        nn.init.zeros_(self.log_std.weight)
        nn.init.constant_(self.log_std.bias, log_std_init)
        self.mu = nn.Identity()  # unused: the mean is the BC policy's
        self.latent_pi = nn.Identity()

    def get_action_dist_params(self, obs: Tensor) -> tuple[Tensor, Tensor, dict]:
        state = obs.float()
        context = state.new_zeros(state.shape[0], 0)
        features = self.bc.actor_features(state, context)
        world = self.bc.mean_action(features, state)
        scaled = 2.0 * (world - self.action_low) / (self.action_high - self.action_low) - 1.0
        mean = torch.atanh(scaled.clamp(-1.0 + _EDGE, 1.0 - _EDGE))
        log_std = self.log_std(features).clamp(-20.0, 2.0)  # SB3's LOG_STD_MIN / MAX
        return mean, log_std, {}


class BCSACPolicy(SACPolicy):
    """SB3's SAC policy whose actor is a :class:`BCActor` around ``bc_policy``."""

    def __init__(self, *args, bc_policy: ContextualPolicy, log_std_init: float = -2.0, **kwargs):
        # SB3 builds the actor inside __init__; stash what make_actor needs on the class
        # instance dict before nn.Module's own attributes exist
        object.__setattr__(self, "_bc_args", (bc_policy, log_std_init))
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor=None) -> BCActor:
        kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        actor = BCActor(**{**kwargs, "net_arch": []})
        actor.attach(*self._bc_args)
        return actor.to(self.device)


@dataclass
class SACSettings:
    learning_rate: Annotated[float, Above(0)] = 3e-4
    buffer_size: Positive = 100_000
    batch_size: Positive = 256
    gamma: Annotated[float, Above(0), AtMost(1)] = 0.99
    tau: Annotated[float, Above(0), AtMost(1)] = 0.005
    ent_coef: str = "auto_0.1"
    critic_hidden: tuple[int, ...] = (256, 256)
    log_std_init: float = -2.0
    # training episodes in which only the critics learn (the actor and the entropy
    # coefficient stay as BC left them): an untrained critic's gradients would first undo BC
    critic_warmup_trials: Count = 0
    device: Device = "cpu"


class WarmupSAC(SAC):
    """SAC whose actor and entropy coefficient stay fixed for the first
    ``critic_warmup_trials`` training episodes, then learn from a fresh optimizer state."""

    critic_warmup_trials: int = 0

    def _update_learning_rate(self, optimizers) -> None:
        super()._update_learning_rate(optimizers)
        frozen = [self.actor.optimizer]
        if self.ent_coef_optimizer is not None:
            frozen.append(self.ent_coef_optimizer)
        if self._episode_num < self.critic_warmup_trials:
            for optimizer in frozen:
                for group in optimizer.param_groups:
                    group["lr"] = 0.0
        elif not getattr(self, "_warmed_up", False):
            self._warmed_up = True
            for optimizer in frozen:  # no moments left from gradients of the untrained critic
                optimizer.state.clear()


class _EpisodeBudgets(BaseCallback):
    """Counts finished training episodes; at each budget, measures the deterministic actor."""

    def __init__(self, budgets: Sequence[int], measure):
        super().__init__()
        self.budgets, self.measure = sorted(budgets), measure
        self.episodes, self.successes, self.at_budget = 0, [], {}

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
            if done:
                self.episodes += 1
                self.successes.append(bool(info.get("is_success", False)))
                if self.episodes in self.budgets:
                    self.at_budget[self.episodes] = self.measure()
        return self.episodes < self.budgets[-1]


def finetune_on_task(
    bc: ContextualPolicy,
    env_id: str,
    task,
    budgets: Sequence[int],
    eval_seeds: Sequence[int],
    seed: int,
    settings: SACSettings,
) -> dict:
    """SAC from the BC actor on one task until ``max(budgets)`` training episodes.

    Returns the deterministic actor's success on the ``eval_seeds`` episodes of the task
    before any training episode (budget 0, the BC policy itself) and after each budget, and
    the success of every training episode.
    """
    import env  # noqa: F401  (registers the wtl/ envs)

    budgets = sorted(set(budgets))
    if not budgets or budgets[0] < 0:
        raise ValueError(f"bc_sac: trial budgets must be >= 0, got {budgets}")
    train_env = FixedTask(gym.make(env_id), task)
    eval_env = FixedTask(gym.make(env_id), task)
    train_env.reset(seed=seed)
    model = WarmupSAC(
        BCSACPolicy,
        train_env,
        learning_rate=settings.learning_rate,
        buffer_size=settings.buffer_size,
        learning_starts=0,  # the BC actor acts from the first step (no uniform warm-up)
        batch_size=settings.batch_size,
        tau=settings.tau,
        gamma=settings.gamma,
        ent_coef=settings.ent_coef,
        policy_kwargs={
            "bc_policy": bc,
            "log_std_init": settings.log_std_init,
            "net_arch": {"pi": [], "qf": list(settings.critic_hidden)},
        },
        seed=seed,
        device=settings.device,
        verbose=0,
    )
    model.critic_warmup_trials = settings.critic_warmup_trials
    # a logger with no outputs: SB3's default one makes an empty SB3-<date> folder in $TMPDIR
    # per agent, outside --out
    model.set_logger(Logger(folder=None, output_formats=[]))

    def measure() -> float:
        return _success_rate(model, eval_env, eval_seeds)

    callback = _EpisodeBudgets([b for b in budgets if b > 0] or [0], measure)
    at_budget = {0: measure()} if 0 in budgets else {}
    if budgets[-1] > 0:
        episode_steps = train_env.spec.max_episode_steps or 1000
        model.learn(total_timesteps=budgets[-1] * episode_steps, callback=callback)
        at_budget.update(callback.at_budget)
    train_env.close()
    eval_env.close()
    missing = [b for b in budgets if b not in at_budget]
    if missing:
        raise RuntimeError(f"bc_sac: training stopped before trial budgets {missing}")
    return {
        "success_at_budget": {int(b): at_budget[b] for b in budgets},
        "training_episode_success": callback.successes,
    }


def _success_rate(model: SAC, eval_env: gym.Env, seeds: Sequence[int]) -> float:
    wins = []
    for seed in seeds:
        obs, _ = eval_env.reset(seed=int(seed))
        done, success = False, False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = eval_env.step(action)
            success = bool(info.get("is_success", False))
            done = terminated or truncated
        wins.append(success)
    return float(np.mean(wins))
