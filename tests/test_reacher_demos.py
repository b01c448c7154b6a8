"""The reacher demonstrations stage: a stock LeRobot dataset with card, lineage, task table."""

import json

import numpy as np
import torch
import yaml
from conftest import ROOT

from pipeline.config import load_config
from pipeline.lerobot_io import read_columns
from pipeline.runner import run, stage_versions
from pipeline.tasks import read_tasks


def test_loads_in_stock_lerobot_offline(smoke_demos):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    config, _, root = smoke_demos
    params = config.stages["reacher_demos"].params
    n_tasks = params["n_train_tasks"] + params["n_val_tasks"] + params["n_test_tasks"]
    dataset = LeRobotDataset("wtl/reacher_demos", root=root)
    assert dataset.num_episodes == 2 * n_tasks and len(dataset) == 50 * 2 * n_tasks
    assert dataset.meta.total_tasks == n_tasks
    batch = next(iter(torch.utils.data.DataLoader(dataset, batch_size=16, shuffle=True)))
    assert batch["observation.state"].shape == (16, 12) and batch["action"].shape == (16, 2)
    assert set(dataset.meta.info.splits) == {"train", "meta_train", "meta_val", "meta_test"}


def test_card_and_lineage(smoke_demos):
    _, _, root = smoke_demos
    card = (root / "README.md").read_text()
    front = yaml.safe_load(card.split("---")[1])
    assert front["license"] == "apache-2.0" and front["task_categories"] == ["robotics"]
    assert "LeRobot" in front["tags"] and front["configs"][0]["data_files"] == "data/*/*.parquet"
    assert "| meta_train |" in card and "success rate" in card
    lineage = json.loads((root / "meta" / "wtl_lineage.json").read_text())
    assert lineage["stage"] == "reacher_demos" and lineage["seed"] == 0
    assert lineage["version"] == root.name and lineage["code_version"]
    info = json.loads((root / "meta" / "info.json").read_text())
    assert "lineage" not in info  # lerobot drops unknown keys from info.json


def test_task_table_and_demos_are_expert_quality(smoke_demos):
    _, _, root = smoke_demos
    header, tasks = read_tasks(root)
    assert header["env_id"] == "wtl/Reacher-v0"
    assert all(len(t.episodes) == 2 for t in tasks)
    columns = read_columns(
        root, ["task_id", "reversed", "next.reward", "next.success", "episode_index"]
    )
    for task in tasks[:5]:
        rows = columns["task_id"] == task.task_id
        assert set(columns["episode_index"][rows]) == set(task.episodes)
        assert (columns["reversed"][rows] == task.facts["reversed"]).all()
    returns = np.bincount(columns["episode_index"], weights=columns["next.reward"])
    assert returns.mean() > -6  # the expert's level, far from random (about -42)


def test_deterministic_given_the_seed(smoke_demos, tmp_path):
    config, _, root = smoke_demos
    again = run(
        load_config(ROOT / "stages.yaml", "smoke"),
        tmp_path,
        ["reacher_demos"],
        quiet=True,
        log=lambda *_: None,
    )["reacher_demos"]
    assert again.name == root.name  # same params, code and inputs: same version
    a = read_columns(root, ["observation.state", "action"])
    b = read_columns(again, ["observation.state", "action"])
    np.testing.assert_array_equal(a["observation.state"], b["observation.state"])
    np.testing.assert_array_equal(a["action"], b["action"])
    assert stage_versions(config)["reacher_demos"]["version"] == root.name


def test_the_demonstrator_has_a_body_of_its_own_and_action_is_the_agents(smoke_demos):
    """Paper appendix B: a demonstration does not reveal the agent's dynamics. Each demo's
    demonstrator reverses its joints independently of the task; its commands are stored as
    `demonstrator_action`, and `action` replays the demonstration in the agent's body."""
    import gymnasium as gym

    import env  # noqa: F401
    from env.reacher import ReacherTask
    from pipeline.seeds import stream_seed

    config, _, root = smoke_demos
    seed = config.stages["reacher_demos"].params["seed"]
    keys = [
        "episode_index",
        "task_id",
        "episode_in_task",
        "observation.state",
        "action",
        "reversed",
        "demonstrator_action",
        "demonstrator_reversed",
    ]
    c = read_columns(root, keys)
    first = np.flatnonzero(np.r_[True, c["episode_index"][1:] != c["episode_index"][:-1]])
    own, task = c["demonstrator_reversed"][first], c["reversed"][first]
    assert (own != task).any(axis=1).mean() > 0.3  # independent draws: often not the task's
    assert len({tuple(r) for r in own}) > 1
    signs = np.where(c["demonstrator_reversed"], -1.0, 1.0) * np.where(c["reversed"], -1, 1)
    np.testing.assert_allclose(c["action"], c["demonstrator_action"] * signs, atol=1e-6)
    # replaying `action` in the agent's own body gives the demonstration's states
    e = gym.make("wtl/Reacher-v0")
    for episode in (0, 5):
        rows = np.flatnonzero(c["episode_index"] == episode)
        t, k = int(c["task_id"][rows[0]]), int(c["episode_in_task"][rows[0]])
        agent = ReacherTask(0, tuple(bool(r) for r in c["reversed"][rows[0]]))
        obs, _ = e.reset(seed=stream_seed("demo", seed, t, k, 0), options={"task": agent})
        for row in rows[:20]:
            np.testing.assert_allclose(
                obs[[0, 1, 2, 3, 8, 9]], c["observation.state"][row][[0, 1, 2, 3, 8, 9]], atol=1e-4
            )
            obs, *_ = e.step(c["action"][row])
