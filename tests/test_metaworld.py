"""The Meta-World suite: metaworld 3.1 on MuJoCo 4 (one patched method), the expert through
any hand, the demos stage's split and demonstrator hands, and the generic trials stage."""

import numpy as np
import pytest
from conftest import ROOT, smoke_outputs

from pipeline.config import load_config
from pipeline.lerobot_io import read_columns
from pipeline.runner import run
from pipeline.tasks import read_tasks


@pytest.fixture(scope="module")
def metaworld_smoke(tmp_path_factory):
    out = smoke_outputs(tmp_path_factory)
    config = load_config(ROOT / "stages.yaml", "smoke")
    paths = run(config, out, ["metaworld_trials"], quiet=True, log=lambda *_: None)
    return config, paths


def test_the_expert_succeeds_through_a_reversed_hand_and_a_plain_policy_does_not():
    from env.metaworld import MetaWorldEnv, MetaWorldExpert, MetaWorldTask, benchmark_tasks, goal_of

    name, vec = benchmark_tasks("ML1:reach-v3", 0)["train"][0]
    task = MetaWorldTask(name, tuple(vec), tuple(goal_of(name, vec)), (True, True, False))
    outcomes = {}
    for label, acting_as in [("expert", task), ("unaware", task.with_reversed((False,) * 3))]:
        env = MetaWorldEnv(task)  # without the weld patch, MuJoCo 4 refuses this line
        obs, _ = env.reset()
        assert not obs[-3:].any()  # the goal is hidden
        act = MetaWorldExpert().batch_policy([acting_as])
        success = False
        for step in range(150):
            obs, reward, terminated, _, info = env.step(act(obs[None], step)[0])
            if terminated:
                success = info["is_success"] and reward == 1.0
                break
        outcomes[label] = success
    # the expert commands through the task's hand; one that assumes plain axes misses
    assert outcomes == {"expert": True, "unaware": False}


def test_demos_follow_metaworlds_split_with_demonstrator_hands_of_their_own(metaworld_smoke):
    config, paths = metaworld_smoke
    params = config.stages["metaworld_demos"].params
    header, tasks = read_tasks(paths["metaworld_demos"])
    assert header["env_id"] == "env.metaworld:wtl/MetaWorld-v0"
    counts = {s: sum(t.split == s for t in tasks) for s in ("meta_train", "meta_val", "meta_test")}
    hands = params["hands_per_goal"]
    assert hands > 1 and counts == {
        "meta_train": params["train_goals"] * hands,
        "meta_val": params["val_goals"] * hands,
        "meta_test": params["test_goals"] * hands,
    }
    # each goal is `hands` tasks with hand axes of their own
    by_goal: dict[tuple, list] = {}
    for t in tasks:
        by_goal.setdefault(tuple(t.facts["rand_vec"]), []).append(tuple(t.facts["reversed"]))
    assert all(len(axes) == hands for axes in by_goal.values())
    assert any(len(set(axes)) > 1 for axes in by_goal.values())
    # meta-test goals are Meta-World's test tasks: none is a train goal
    train_goals = {tuple(t.facts["rand_vec"]) for t in tasks if t.split != "meta_test"}
    assert not any(
        tuple(t.facts["rand_vec"]) in train_goals for t in tasks if t.split == "meta_test"
    )
    cols = read_columns(
        paths["metaworld_demos"],
        ["action", "demonstrator_action", "reversed", "demonstrator_reversed", "next.success"],
    )
    signs = lambda axes: np.where(axes, -1.0, 1.0)  # noqa: E731
    # `action` is the agent's command for the demonstrator's motion
    expected = cols["demonstrator_action"][:, :3] * signs(cols["demonstrator_reversed"])
    np.testing.assert_allclose(cols["action"][:, :3], expected * signs(cols["reversed"]))
    assert (cols["demonstrator_reversed"] != cols["reversed"]).any()
    assert cols["next.success"].any()


def test_the_generic_trials_stage_runs_on_the_suite(metaworld_smoke):
    _, paths = metaworld_smoke
    header, tasks = read_tasks(paths["metaworld_trials"])
    assert header["env_id"] == "env.metaworld:wtl/MetaWorld-v0"
    assert all(t.split == "meta_train" and t.episodes for t in tasks)


def test_a_process_that_imported_no_suite_makes_the_env_by_the_datasets_env_id(
    metaworld_smoke,
):
    import json
    import subprocess
    import sys

    # a training seed's process imports the generic stage only, then makes the env to read
    # its action box (train_policy.action_bounds): by the bare registry id that failed
    _, paths = metaworld_smoke
    env_id = read_tasks(paths["metaworld_demos"])[0]["env_id"]
    code = (
        "import json, sys; from pipeline.rollout import make_vector_env; "
        "e = make_vector_env(sys.argv[1], 1); print(json.dumps(e.single_action_space.shape))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, env_id], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout.strip().splitlines()[-1]) == [4]


def test_a_bare_env_draws_its_task_from_the_reset_seed():
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import env.metaworld  # noqa: F401  (registers wtl/MetaWorld-v0)

    bare = gym.make("wtl/MetaWorld-v0")  # as lerobot-eval makes it: no task given
    drawn = []
    for seed in (3, 3, 4):
        bare.reset(seed=seed)
        drawn.append(bare.unwrapped.task)
    assert drawn[0] == drawn[1] and drawn[0] != drawn[2]
    check_env(bare.unwrapped, skip_render_check=True)


@pytest.mark.timeout(120)
def test_drawn_tasks_reset_and_an_env_holds_one_metaworld_env_at_a_time():
    import gc

    from metaworld.sawyer_xyz_env import SawyerXYZEnv

    from env.metaworld import MetaWorldEnv, MetaWorldTask

    # goals drawn as Meta-World draws them: a vector drawn uniformly from the reset space
    # and frozen made some resets loop forever (this loop did not end in 300 s)
    rng = np.random.default_rng(0)
    tasks = [MetaWorldTask.draw(rng) for _ in range(40)]
    assert len({t.env_name for t in tasks}) >= 5
    gc.collect()
    before = sum(issubclass(type(o), SawyerXYZEnv) for o in gc.get_objects())
    env = MetaWorldEnv()
    for task in tasks:
        obs, _ = env.reset(options={"task": task})
        np.testing.assert_allclose(env.inner._target_pos, task.goal)
    gc.collect()
    # one Meta-World env per wtl env, whatever environments its tasks came from
    assert sum(issubclass(type(o), SawyerXYZEnv) for o in gc.get_objects()) - before == 1
