"""Meta-World tasks (Farama's ``metaworld`` 3.1) behind the interface our envs share.

A task is a Meta-World environment (``env_name``), one of its goal variations (the
``rand_vec`` Meta-World's benchmarks draw: object and goal positions), and per hand axis
whether the agent's command is reversed (``reversed``, x, y, z). The goal is hidden from the
observation, as in Meta-World's meta-learning benchmarks (``partially_observable``); the
scripted expert, which knows the task, gets it from ``goal``. Reward 1 and termination on
Meta-World's ``info["success"]`` (its protocol scores success at any step), else 0.

Why the reversal: a Meta-World demonstration shows its goal, so a demo alone determines the
task and no trial is needed. As in the paper's reacher ("the agent's joint orientations may
not match that of the task demonstration", appendix B), the demonstrator's hand has axes of
its own, drawn independently of the agent's, so only the agent's own trial tells how its
commands move it.
"""

from __future__ import annotations

import functools
import pickle
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.envs.registration import register, registry

from env.task_slot import TaskSlot

OBS_DIM, ACT_DIM = 39, 4  # hand xyz, gripper, 2 objects' pose, the previous 18, goal xyz
MAX_EPISODE_STEPS = 150  # Meta-World's is 500; its experts mostly succeed within ~120 (docs)
METAWORLD_ID = "wtl/MetaWorld-v0"
# The id the pipeline makes it by (the datasets' `env_id`): gymnasium imports the module
# before its "module:id" lookup, so any process can make it, one that has imported no suite
# (a training seed's own process) too.
METAWORLD_ENV = f"env.metaworld:{METAWORLD_ID}"

# Registered here, not in env/__init__.py, which every suite imports: adding this suite
# leaves the reacher's and the gripper's stage versions as they were. A user reaches it by
# `import env.metaworld` or gym.make(METAWORLD_ENV).
if METAWORLD_ID not in registry:
    register(
        id=METAWORLD_ID,
        entry_point="env.metaworld:MetaWorldEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
_WELD = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 5.0]


def _patch_mocap_welds() -> None:
    """metaworld 3.1 assigns 11 numbers to a weld's eq_data, which has 12 fields since
    MuJoCo 4 (mjNEQDATA): write its 11 and leave the new one at the model's value."""
    from metaworld.sawyer_xyz_env import SawyerMocapBase

    def reset_mocap_welds(self) -> None:
        model = self.model
        if model.nmocap > 0 and model.eq_data is not None:
            for i in range(model.eq_data.shape[0]):
                if model.eq_type[i] == mujoco.mjtEq.mjEQ_WELD:
                    model.eq_data[i, : len(_WELD)] = _WELD

    SawyerMocapBase.reset_mocap_welds = reset_mocap_welds


def metaworld():
    """The ``metaworld`` package, patched for MuJoCo 4 (imported on first use)."""
    import metaworld as mw
    import metaworld.policies  # noqa: F401  (the scripted experts)

    if not getattr(mw, "_wtl_patched", False):
        _patch_mocap_welds()
        mw._wtl_patched = True
    return mw


@dataclass(frozen=True)
class MetaWorldTask:
    env_name: str  # e.g. "reach-v3"
    rand_vec: tuple[float, ...]  # Meta-World's goal variation
    goal: tuple[float, float, float]  # where the goal is (the expert's; hidden from the agent)
    reversed: tuple[bool, bool, bool] = (False, False, False)  # per hand axis x, y, z

    @property
    def action_signs(self) -> np.ndarray:
        return np.array([-1.0 if r else 1.0 for r in self.reversed] + [1.0])

    def with_reversed(self, reversed_: tuple[bool, bool, bool]) -> MetaWorldTask:
        return MetaWorldTask(self.env_name, self.rand_vec, self.goal, tuple(reversed_))

    def to_dict(self) -> dict:
        return {
            "env_name": self.env_name,
            "rand_vec": [float(v) for v in self.rand_vec],
            "goal": [float(v) for v in self.goal],
            "reversed": [bool(r) for r in self.reversed],
        }

    @classmethod
    def from_any(cls, task: MetaWorldTask | dict) -> MetaWorldTask:
        if isinstance(task, MetaWorldTask):
            return task
        return cls(
            str(task["env_name"]),
            tuple(float(v) for v in task["rand_vec"]),
            tuple(float(v) for v in task["goal"]),
            tuple(bool(r) for r in task.get("reversed", (False, False, False))),
        )

    def describe(self) -> str:
        flips = "".join("R" if r else "N" for r in self.reversed)
        return f"{self.env_name}, goal hidden, hand axes {flips}"

    @classmethod
    def draw(cls, rng: np.random.Generator) -> MetaWorldTask:
        """A fresh task: an ML10 environment, a goal from its own reset space, hand axes."""
        split = metaworld().env_dict.ML10_V3
        names = [*split["train"], *split["test"]]
        name = names[int(rng.integers(len(names)))]
        vec = draw_rand_vec(name, rng)
        return cls(name, tuple(vec), tuple(goal_of(name, vec)), draw_axes(rng))


def draw_axes(rng: np.random.Generator) -> tuple[bool, bool, bool]:
    """A hand: each axis x, y, z reversed with probability 1/2."""
    return tuple(bool(b) for b in rng.random(3) < 0.5)


def benchmark_tasks(benchmark: str, seed: int) -> dict[str, list[tuple[str, np.ndarray]]]:
    """Meta-World's own task split: ``{"train": [(env_name, rand_vec)...], "test": ...}``.
    ``benchmark``: ``ML10``, or ``ML1:<env_name>`` (goal variation of one environment)."""
    mw = metaworld()
    if benchmark == "ML10":
        bench = mw.ML10(seed=seed)
    elif benchmark.startswith("ML1:"):
        bench = mw.ML1(benchmark.split(":", 1)[1], seed=seed)
    else:
        raise ValueError(f"unknown Meta-World benchmark {benchmark!r}; ML10 or ML1:<env name>")

    def unpack(tasks) -> list[tuple[str, np.ndarray]]:
        return [(t.env_name, np.asarray(pickle.loads(t.data)["rand_vec"])) for t in tasks]

    return {"train": unpack(bench.train_tasks), "test": unpack(bench.test_tasks)}


@functools.cache
def _scratch_env() -> MetaWorldEnv:
    """One env per process for looking tasks up (building a Meta-World env takes a while)."""
    return MetaWorldEnv()


def goal_of(env_name: str, rand_vec: np.ndarray) -> np.ndarray:
    """Where a task's goal is: Meta-World places it at reset, from the task's ``rand_vec``."""
    env = _scratch_env()
    env.reset(options={"task": MetaWorldTask(env_name, tuple(rand_vec), (0.0, 0.0, 0.0))})
    return env.inner._target_pos.copy()


def draw_rand_vec(env_name: str, rng: np.random.Generator) -> np.ndarray:
    """A goal variation of ``env_name`` as Meta-World draws its benchmarks' (an unfrozen
    reset): its resets redraw until the scene is valid (say, the object away from the goal),
    so a vector drawn uniformly from the reset space and then frozen can make reset loop
    forever."""
    inner = _scratch_env().env(env_name)
    inner._freeze_rand_vec, inner._set_task_called, inner.seeded_rand_vec = False, True, True
    inner.seed(int(rng.integers(2**31)))  # its reset ignores a seed argument
    inner.reset()
    return np.array(inner._last_rand_vec, dtype=np.float64)


class MetaWorldEnv(TaskSlot, gym.Env):
    """One Meta-World environment at a time, chosen by the task (rebuilt when it changes)."""

    metadata = {"render_modes": []}

    def __init__(self, task: MetaWorldTask | dict | None = None):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACT_DIM,), np.float32)
        self.task = None if task is None else MetaWorldTask.from_any(task)
        self.inner = None

    def env(self, env_name: str):
        """The Meta-World env of ``env_name``: the one held, or a new one in its place. One at
        a time, because each holds ~19 MB: every ML10 environment kept in each of a stage's
        32 sub-envs was 9.3 GB (480 envs); a rebuild costs ~30 ms, and a sub-env's tasks
        come grouped by environment, so rebuilds are rare."""
        classes = metaworld().env_dict.ALL_V3_ENVIRONMENTS
        if env_name not in classes:
            raise ValueError(f"unknown Meta-World environment {env_name!r}")
        if type(self.inner) is not classes[env_name]:
            self.close()
            self.inner = classes[env_name]()
        return self.inner

    def close(self):
        if self.inner is not None:
            self.inner.close()
            self.inner = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options and options.get("task") is not None:
            self.task = MetaWorldTask.from_any(options["task"])
        if not self.task_given:  # a bare gym.make (lerobot-eval): a task from the seed
            self.play_drawn(MetaWorldTask.draw(self.np_random))
        task = self.task
        inner = self.env(task.env_name)
        data = {
            "env_cls": type(inner),
            "rand_vec": np.asarray(task.rand_vec),
            "partially_observable": True,
        }
        inner.set_task(metaworld().Task(env_name=task.env_name, data=pickle.dumps(data)))
        obs, _ = inner.reset()
        return obs.astype(np.float32), {"is_success": False}

    def step(self, action):
        command = np.asarray(action, dtype=np.float64) * self.task.action_signs
        obs, _, _, _, info = self.inner.step(np.clip(command, -1.0, 1.0))
        success = bool(info["success"])
        return obs.astype(np.float32), float(success), success, False, {"is_success": success}


class MetaWorldExpert:
    """Meta-World's scripted policy for each task's environment, given the goal the agent
    does not see, commanding through the hand of the task it acts in."""

    def batch_policy(self, tasks):
        policies = metaworld().policies.ENV_POLICY_MAP
        tasks = [MetaWorldTask.from_any(t) for t in tasks]
        scripted = [policies[t.env_name]() for t in tasks]

        def act(obs: np.ndarray, _step: int) -> np.ndarray:
            out = np.zeros((len(tasks), ACT_DIM))
            for i, (task, policy) in enumerate(zip(tasks, scripted, strict=True)):
                full = np.asarray(obs[i], dtype=np.float64).copy()
                full[-3:] = task.goal
                out[i] = np.clip(policy.get_action(full), -1.0, 1.0) * task.action_signs
            return out

        return act
