"""`wtl eval`: lerobot-eval's eval_info.json, and clear errors on bad input."""

import json
import re

import pytest

from pipeline.cli import main
from policies.factory import make_policy

LEROBOT_OVERALL = {
    "avg_sum_reward",
    "avg_max_reward",
    "pc_success",
    "n_episodes",
    "eval_s",
    "eval_ep_s",
    "video_paths",
    "predicted_video_paths",
}


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    root = tmp_path_factory.mktemp("ckpt")
    for method, policy_type in (
        ("mil", "wtl_mil"),
        ("wtl_trial", "wtl_trial"),
        ("wtl", "wtl_retrial"),
    ):
        make_policy(policy_type, 12, 2).save_pretrained(root / method)
    return root


def test_eval_writes_lerobot_eval_info(checkpoints, tmp_path):
    argv = [
        "eval",
        f"--policy.path={checkpoints / 'wtl'}",
        f"--policy.trial_path={checkpoints / 'wtl_trial'}",
        "--env.type=reacher",
        "--eval.n_episodes=6",
        f"--output_dir={tmp_path}",
        "--seed=3",
    ]
    assert main(argv) == 0
    info = json.loads((tmp_path / "eval_info.json").read_text())
    assert {"per_task", "per_group", "overall"} <= set(info)
    assert LEROBOT_OVERALL <= set(info["overall"]) and info["overall"]["n_episodes"] == 6
    task = info["per_task"][0]
    assert {"task_group", "task_id", "metrics"} <= set(task)
    assert {
        "sum_rewards",
        "max_rewards",
        "successes",
        "video_paths",
        "predicted_video_paths",
    } <= set(task["metrics"])
    for group in info["per_group"].values():
        assert {"avg_sum_reward", "avg_max_reward", "pc_success", "n_episodes"} <= set(group)
    assert info["method"] == "wtl" and "trial_overall" in info["wtl"]


def test_eval_single_policy_with_video(checkpoints, tmp_path):
    argv = [
        "eval",
        f"--policy.path={checkpoints / 'mil'}",
        "--env.type=wtl_reacher",  # lerobot-eval's name of the env type works too
        "--eval.n_episodes=2",
        f"--output_dir={tmp_path}",
        "--eval.videos=1",
    ]
    assert main(argv) == 0
    info = json.loads((tmp_path / "eval_info.json").read_text())
    (video,) = info["overall"]["video_paths"]
    assert video.endswith(".mp4") and (tmp_path / "videos").is_dir()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--policy.path={tmp}/nowhere"], "--policy.path={tmp}/nowhere: "),
        (["--policy.path={ckpt}/wtl"], "--policy.trial_path (the WTL trial policy) is required"),
        (
            ["--policy.path={ckpt}/wtl", "--policy.trial_path={ckpt}/mil"],
            "checkpoint of a 'wtl_mil' policy, expected wtl_trial",
        ),
        (
            ["--policy.path={ckpt}/mil", "--policy.trial_path={ckpt}/wtl_trial"],
            "only for a WTL re-trial policy",
        ),
        (["--policy.path={ckpt}/mil", "--env.type=nope"], "--env.type=nope: unknown"),
        (["--policy.path={ckpt}/mil", "--demos.root={tmp}"], "wtl_tasks.json: missing"),
    ],
)
def test_bad_input_is_a_clear_error(checkpoints, tmp_path, capsys, args, message):
    fill = {"ckpt": checkpoints, "tmp": tmp_path}
    argv = ["eval", *[a.format(**fill) for a in args], f"--output_dir={tmp_path / 'o'}"]
    assert main(argv) == 2
    assert message.format(**fill) in capsys.readouterr().err


def test_feature_mismatch_names_the_dataset(smoke_demos, tmp_path, capsys):
    _, _, demos_root = smoke_demos
    make_policy("wtl_mil", 10, 2).save_pretrained(tmp_path / "small")
    argv = [
        "eval",
        f"--policy.path={tmp_path / 'small'}",
        f"--demos.root={demos_root}",
        "--eval.n_episodes=2",
        f"--output_dir={tmp_path / 'o'}",
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert str(demos_root) in err and "observation.state has 12 dims" in err and "takes 10" in err


def test_eval_adapts_the_maml_policy_on_each_tasks_demo(tmp_path):
    make_policy("wtl_mil_maml", 12, 2, inner_lr=0.1).save_pretrained(tmp_path / "maml")
    argv = [
        "eval",
        f"--policy.path={tmp_path / 'maml'}",
        "--env.type=reacher",
        "--eval.n_episodes=3",
        f"--output_dir={tmp_path / 'eval'}",
    ]
    assert main(argv) == 0
    info = json.loads((tmp_path / "eval" / "eval_info.json").read_text())
    assert info["method"] == "mil_maml" and info["overall"]["n_episodes"] == 3


def test_eval_defaults_to_a_dated_output_dir_and_takes_policy_device(
    checkpoints, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    argv = ["eval", f"--policy.path={checkpoints / 'mil'}", "--eval.n_episodes=2"]
    assert main([*argv, "--policy.device=cpu"]) == 0
    (info,) = (tmp_path / "outputs" / "eval").glob("*/*/eval_info.json")
    day, run = info.parent.parent.name, info.parent.name
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", day) and re.fullmatch(
        r"\d{2}-\d{2}-\d{2}_reacher_wtl_mil", run
    )
