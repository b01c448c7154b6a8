"""Stock LeRobot and gymnasium, in subprocesses that never import this project themselves,
load our policy types, processors and env types through the plugin distributions
(``lerobot_policy_wtl``, ``lerobot_env_wtl``) that ``uv sync`` installs."""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import STARTING_ENVIRONMENT

BIN = Path(sys.executable).parent
OURS = ("policies", "env", "pipeline", "lerobot_policy_wtl", "lerobot_env_wtl")


def stock_python(code: str, cwd: Path) -> subprocess.CompletedProcess:
    """``code`` in a fresh interpreter, outside the repo (so nothing of ours is on the path
    but what the venv installed), with the environment a user has."""
    prelude = f"import sys\nOURS = {OURS!r}\n"
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        cwd=cwd,
        env=STARTING_ENVIRONMENT,
        capture_output=True,
        text=True,
        timeout=300,
    )


def checkpoints(paths: dict) -> dict[str, Path]:
    """policy type -> one trained checkpoint of it (a training seed's) from the smoke pipeline."""
    found = {}
    for path in map(Path, paths.values()):
        for seed in sorted(path.glob("seed_*/config.json")):
            found.setdefault(json.loads(seed.read_text())["type"], seed.parent)
    return found


def test_stock_lerobot_loads_every_policy_type(smoke_pipeline, tmp_path):
    _, _, paths = smoke_pipeline
    found = checkpoints(paths)
    assert set(found) == {"wtl_bc", "wtl_mil", "wtl_mil_maml", "wtl_trial", "wtl_retrial"}
    for path in found.values():
        assert (path / "policy_preprocessor.json").is_file(), path
        assert (path / "policy_postprocessor.json").is_file(), path
    result = stock_python(
        f"""
        from lerobot.configs import PreTrainedConfig
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors
        from lerobot.utils.import_utils import register_third_party_plugins
        assert not [m for m in sys.modules if m.split(".")[0] in OURS]
        register_third_party_plugins()
        for path in {[str(p) for p in found.values()]!r}:
            cfg = PreTrainedConfig.from_pretrained(path)
            policy = get_policy_class(cfg.type).from_pretrained(path)
            pre, post = make_pre_post_processors(cfg, pretrained_path=path)
            print(cfg.type, type(policy).__name__, len(pre.steps), len(post.steps))
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    lines = sorted(line for line in result.stdout.split("\n") if line.startswith("wtl_"))
    assert [line.split()[:2] for line in lines] == [
        ["wtl_bc", "BCPolicy"],
        ["wtl_mil", "MILPolicy"],
        ["wtl_mil_maml", "MAMLMILPolicy"],
        ["wtl_retrial", "WTLRetrialPolicy"],
        ["wtl_trial", "WTLTrialPolicy"],
    ]


def lerobot_eval(policy: Path, env_type: str, out: Path, episodes: int, batch: int = 0):
    """``batch``: episodes per vector env (0: all of them in one, LeRobot's async env of a
    process per episode; 1: LeRobot's sync env, no env processes)."""
    return subprocess.run(
        [
            str(BIN / "lerobot-eval"),
            f"--policy.path={policy}",
            f"--env.type={env_type}",
            f"--eval.n_episodes={episodes}",
            f"--eval.batch_size={batch or episodes}",
            f"--output_dir={out}",
        ],
        cwd=out.parent,
        env=STARTING_ENVIRONMENT,
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.parametrize("suite", ["reacher", "gripper"])
def test_stock_lerobot_eval_runs_our_bc_on_our_env(smoke_pipeline, tmp_path, suite):
    _, _, paths = smoke_pipeline
    # the reacher in LeRobot's default async env (its env processes import our plugin), the
    # gripper in its sync env: each env process pays LeRobot's ~15 s import once more
    batch = 1 if suite == "gripper" else 0
    result = lerobot_eval(
        Path(paths[f"{suite}_bc"]) / "seed_0", f"wtl_{suite}", tmp_path / "eval", 2, batch
    )
    assert result.returncode == 0, result.stderr[-3000:]
    info = json.loads((tmp_path / "eval" / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 2
    (task,) = info["per_task"]
    assert task["task_group"] == f"wtl_{suite}"
    rewards = task["metrics"]["sum_rewards"]
    assert len(rewards) == 2
    if suite == "reacher":  # dense reward: two seeded tasks, not one twice
        assert rewards[0] != rewards[1]
    assert all(Path(p).is_file() for p in info["overall"]["video_paths"])


def test_stock_lerobot_eval_names_wtl_eval_for_a_policy_that_needs_a_demo(smoke_pipeline, tmp_path):
    _, _, paths = smoke_pipeline
    result = lerobot_eval(
        Path(paths["reacher_mil"]) / "seed_0", "wtl_reacher", tmp_path / "eval", 1
    )
    assert result.returncode != 0
    assert "wtl_mil acts on a demonstration" in result.stderr
    assert "`wtl eval`" in result.stderr
    assert "KeyError" not in result.stderr


def test_bare_gym_make_resets_to_seeded_tasks_and_passes_check_env(tmp_path):
    result = stock_python(
        """
        import gymnasium as gym
        from gymnasium.utils.env_checker import check_env
        for env_id in ("env:wtl/Gripper-v0", "env:wtl/Reacher-v0"):
            env = gym.make(env_id)  # the module:id form imports our registration
            check_env(env.unwrapped, skip_render_check=True)
            tasks = [env.reset(seed=s)[1]["task"] for s in (0, 0, 1)]
            print(env_id, tasks[0] == tasks[1], tasks[0] != tasks[2])
        """,
        tmp_path,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.split("\n")[-3:-1] == [
        "env:wtl/Gripper-v0 True True",
        "env:wtl/Reacher-v0 True True",
    ]
