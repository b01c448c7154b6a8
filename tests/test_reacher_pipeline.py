"""The whole reacher pipeline at the smoke preset: every dataset, checkpoint and result."""

import json

import numpy as np
import pytest
import torch
from conftest import remake_stage, run_stage_again

from pipeline.cli import main
from pipeline.episode_bank import load_episode_bank
from pipeline.lineage import read_lineage
from pipeline.runner import status
from pipeline.tasks import read_tasks


def test_every_stage_materialised_and_up_to_date(smoke_pipeline):
    config, out, paths = smoke_pipeline
    assert set(paths) == set(config.upstream_closure(list(config.default_targets)))
    assert all(s.state == "up to date" for s in status(config, out) if s.stage in paths)
    for name in ("reacher_bc", "reacher_mil", "reacher_wtl_trial", "reacher_wtl"):
        for seed in config.stages[name].params["seeds"]:
            seed_dir = paths[name] / f"seed_{seed}"
            assert (seed_dir / "model.safetensors").is_file()
            assert (seed_dir / "train_log.csv").read_text().startswith("step,loss")
            assert list((seed_dir / "snapshots").iterdir())
        assert json.loads((paths[name] / "wtl_lineage.json").read_text())["stage"] == name


def test_trials_dataset_knows_its_task_demo_and_rewards(smoke_pipeline):
    config, _, paths = smoke_pipeline
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    trials_root = paths["reacher_trials"]
    dataset = LeRobotDataset("wtl/reacher_trials", root=trials_root)
    n_train = config.stages["reacher_demos"].params["n_train_tasks"]
    n_seeds = len(config.stages["reacher_wtl_trial"].params["seeds"])
    per_task = config.stages["reacher_trials"].params["trials_per_task"]
    assert dataset.num_episodes == n_train * n_seeds * per_task
    header, tasks = read_tasks(trials_root)
    assert header["conditioned_on"]["stage"] == "reacher_demos"
    assert header["conditioned_on"]["version"] == paths["reacher_demos"].name
    trials = load_episode_bank(trials_root, ("task_id", "cond_episode_index", "episode_return"))
    demos = load_episode_bank(paths["reacher_demos"], ("task_id",))
    cond = trials.columns["cond_episode_index"]
    # each trial was conditioned on a demonstration of its own task
    np.testing.assert_array_equal(demos.columns["task_id"][cond], trials.columns["task_id"])
    np.testing.assert_allclose(trials.columns["episode_return"], trials.returns, rtol=1e-5)
    card = (trials_root / "README.md").read_text()
    assert "trial success rate" in card and paths["reacher_demos"].name in card


def test_trials_do_not_depend_on_what_ran_before_in_the_process(smoke_pipeline, tmp_path):
    """pi_I samples its actions: the stage seeds that sampling, so a trials dataset is a
    function of its inputs and seed (here: re-collected after scrambling torch's RNG)."""
    import torch

    from pipeline.registry import get_stage
    from pipeline.runner import StageContext

    config, _, paths = smoke_pipeline
    spec = config.stages["reacher_trials"]
    registered = get_stage(spec.fn)
    inputs = {role: paths[upstream] for role, upstream in spec.deps.items()}
    lineage = read_lineage(paths["reacher_trials"])
    torch.manual_seed(12345)
    torch.rand(1000)
    ctx = StageContext("reacher_trials", "again", tmp_path, inputs, lineage, quiet=True)
    registered.fn(registered.params_type(**spec.params), ctx)
    again = load_episode_bank(tmp_path)
    first = load_episode_bank(paths["reacher_trials"])
    np.testing.assert_array_equal(again.actions, first.actions)
    np.testing.assert_array_equal(again.states, first.states)


def test_seeds_in_processes_of_their_own_make_the_same_files(smoke_pipeline, tmp_path, monkeypatch):
    """With ``ctx.processes`` > 1 the demos are recorded in pieces, and pi_II's seeds train
    and every seed's meta-test episodes roll out in processes of their own: the same files
    as one after another in one process."""
    from pipeline import demos
    from pipeline.stages import meta_test_rollouts, train_policy

    monkeypatch.setattr(train_policy, "SPLIT_MIN_STEPS", 1)  # the smoke preset trains 20
    monkeypatch.setattr(demos, "SPLIT_MIN_EPISODES", 1)
    monkeypatch.setattr(meta_test_rollouts, "SPLIT_MIN_EPISODES", 1)
    # (pi_I's seeds' trials in pieces: tests/test_ray_executor.py, as Ray tasks)
    for name in ("reacher_demos", "reacher_wtl", "reacher_rollouts"):
        timings = remake_stage(smoke_pipeline, name, tmp_path / name)
        assert set(timings) == ({"seed_0", "seed_1"} if name == "reacher_wtl" else set())
    assert demos._pieces(10, 4, 4) == [range(0, 4), range(4, 8), range(8, 10)]  # whole batches
    assert demos._pieces(10, 2, 2) == [range(0, 6), range(6, 10)]


def test_results_file_and_figure(smoke_pipeline, capsys):
    config, out, paths = smoke_pipeline
    eval_root = paths["reacher_eval"]
    assert (eval_root / "figure4.png").stat().st_size > 1000
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    n_test = config.stages["reacher_demos"].params["n_test_tasks"]
    n_seeds = len(config.stages["reacher_bc"].params["seeds"])
    assert set(results["reacher"]) == {"bc", "mil", "mil_maml", "wtl_trial", "wtl", "expert"}
    for method, row in results["reacher"].items():
        assert row["metric"] == "return" and row["n_tasks"] == n_test
        assert row["n_seeds"] == (1 if method == "expert" else n_seeds)
        lo, hi = row["ci95"]
        assert hi - lo > 0  # returns vary over tasks: a bootstrap interval has width
    assert results["reacher"]["expert"]["mean"] > results["reacher"]["bc"]["mean"]
    # paired differences on the same tasks and seeds, with the sign of the mean difference
    diffs = results["differences"]["reacher"]
    for name in ("wtl-mil", "mil-bc"):
        a, b = (results["reacher"][m]["mean"] for m in name.split("-"))
        assert diffs[name]["mean"] == pytest.approx(a - b)
        assert (diffs[name]["n_tasks"], diffs[name]["n_seeds"]) == (n_test, n_seeds)
    # per task group (the reacher's: which joints are reversed), counts adding up
    for row in results["reacher"].values():
        groups = row["per_reversal"]
        assert set(groups) <= {"joints_NN", "joints_NR", "joints_RN", "joints_RR"}
        assert sum(g["n_tasks"] for g in groups.values()) == n_test
    # the outcome matrix: one count per (task, seed) trial / re-trial pair
    matrix = results["outcome_matrices"]["reacher"]
    assert matrix["labels"] == ["failure", "success"]
    assert sum(map(sum, matrix["counts"])) == n_test * n_seeds
    assert main(["results", "--preset", "smoke", "--out", str(out)]) == 0
    table = capsys.readouterr().out
    assert "WTL (Phase II)" in table and "expert" in table and "WTL outcome matrix" in table


def test_rollouts_dataset_has_every_episode_labelled(smoke_pipeline):
    config, _, paths = smoke_pipeline
    keys = ("method", "phase", "policy_seed", "trial_episode_index", "episode_return", "task_id")
    bank = load_episode_bank(paths["reacher_rollouts"], (*keys, "snapshot_step"))
    n_test = config.stages["reacher_demos"].params["n_test_tasks"]
    n_seeds = len(config.stages["reacher_bc"].params["seeds"])
    methods = [m for m in config.stages["reacher_rollouts"].deps if m != "demos"]  # + expert
    final = bank.columns["snapshot_step"] == -1
    assert final.sum() == n_test * (1 + len(methods) * n_seeds)
    # the learning curve: every snapshot of every method on the curve tasks
    curve = config.stages["reacher_rollouts"].params["curve_tasks"]
    snapshots = config.stages["reacher_bc"].params["snapshots"]
    assert (~final).sum() == curve * len(methods) * n_seeds * snapshots
    retrials = np.flatnonzero(bank.columns["phase"] == 2)
    trials = bank.columns["trial_episode_index"][retrials]
    assert (bank.columns["phase"][trials] == 1).all()  # each re-trial points at its trial
    np.testing.assert_array_equal(
        bank.columns["task_id"][trials], bank.columns["task_id"][retrials]
    )
    np.testing.assert_array_equal(
        bank.columns["policy_seed"][trials], bank.columns["policy_seed"][retrials]
    )
    np.testing.assert_allclose(bank.columns["episode_return"], bank.returns, rtol=1e-5)


def test_retrial_batches_imitate_another_demo_of_the_trials_task(smoke_pipeline):
    from pipeline.meta_batches import RetrialSampler
    from policies.factory import make_policy

    _, _, paths = smoke_pipeline
    demos = load_episode_bank(paths["reacher_demos"], ("task_id",))
    trials = load_episode_bank(
        paths["reacher_trials"], ("task_id", "cond_episode_index", "policy_seed")
    )
    config = make_policy("wtl_retrial", 12, 2).config
    sampler = RetrialSampler(demos, trials, config, policy_seed=0)
    batch = sampler.sample(128, np.random.default_rng(0))
    cond, target = batch["_cond_episode"], batch["_target_episode"]
    assert (cond != target).all()  # eq. 3: the test demo is not the conditioning demo
    assert (demos.columns["task_id"][cond] == demos.columns["task_id"][target]).all()
    assert batch["trial.observation.state"].shape[1] == trials.states.shape[1]
    assert batch["trial.reward"].shape == batch["trial.mask"].shape


def test_rescoring_the_same_rollouts_gives_the_same_results(smoke_pipeline, tmp_path):
    """The scoring stage is a function of the rollouts dataset alone: deleted and re-made
    (nothing else re-runs), its results file is the same to the byte. On a copy of the
    outputs: the session's other tests read the scoring stage's dir meanwhile."""
    import shutil

    from pipeline.results import RESULTS_FILE
    from pipeline.runner import run

    config, out, paths = smoke_pipeline
    before = (paths["reacher_eval"] / "meta" / RESULTS_FILE).read_bytes()
    copy = tmp_path / "out"
    for name in config.upstream_closure(["reacher_rollouts"]):
        shutil.copytree(paths[name], copy / name / paths[name].name)
    ran = []
    again = run(config, copy, ["reacher_eval"], quiet=True, log=ran.append)
    assert [line.split()[1] for line in ran if line.startswith("[run]")] == ["reacher_eval"]
    assert again["reacher_eval"].name == paths["reacher_eval"].name
    assert (again["reacher_eval"] / "meta" / RESULTS_FILE).read_bytes() == before


def test_repeated_rollouts_run_algorithm_2_again_in_layouts_of_their_own(smoke_pipeline, tmp_path):
    """``repeats`` 2: every task and seed twice, the first run the stage's own episodes, the
    second in other layouts; each re-trial after its own repeat's trial; a result cell the
    mean of its two episodes."""
    from pipeline.methods import method
    from pipeline.scoring import Grids
    from pipeline.suites import get_suite

    _, _, paths = smoke_pipeline
    out = tmp_path / "rollouts"
    run_stage_again(smoke_pipeline, "reacher_rollouts", out, processes=1, repeats=2)

    keys = ("method", "policy_seed", "task_id", "snapshot_step", "trial_episode_index")
    once = load_episode_bank(paths["reacher_rollouts"], keys)
    twice = load_episode_bank(out, (*keys, "repeat_index"))
    final = np.flatnonzero(twice.columns["snapshot_step"] == -1)
    repeat = twice.columns["repeat_index"][final]
    assert np.bincount(repeat).tolist() == [int((once.columns["snapshot_step"] == -1).sum())] * 2

    def returns_of(bank, rows):
        c = bank.columns
        return {
            (int(c["method"][e]), int(c["policy_seed"][e]), int(c["task_id"][e])): bank.returns[e]
            for e in rows
        }

    first = returns_of(twice, final[repeat == 0])
    assert first == returns_of(once, np.flatnonzero(once.columns["snapshot_step"] == -1))
    second = returns_of(twice, final[repeat == 1])
    assert first.keys() == second.keys()
    assert np.mean([first[k] != second[k] for k in first]) > 0.5  # other targets, other returns
    retrials = final[twice.columns["trial_episode_index"][final] >= 0]
    trials = twice.columns["trial_episode_index"][retrials]
    np.testing.assert_array_equal(
        twice.columns["repeat_index"][trials], twice.columns["repeat_index"][retrials]
    )
    task_id = twice.columns["task_id"]
    np.testing.assert_array_equal(task_id[trials], task_id[retrials])

    grids = Grids(twice, get_suite(twice.header["env_id"]))
    values, tasks, seeds = grids.grid("wtl")
    assert grids.repeats("wtl") == 2
    code = method("wtl").code
    expected = [
        [np.mean([second[(code, s, t)], first[(code, s, t)]]) for s in seeds] for t in tasks
    ]
    np.testing.assert_allclose(values, expected)

    # the viewer plays every shown pair of a cell, the two repeats of a task and seed apart
    from rerun.experimental import RrdReader

    from pipeline.viz import DatasetView, outcome_matrix, write_summary_recording

    write_summary_recording(DatasetView.open(out), tmp_path / "m.rrd")
    players = {
        chunk.entity_path.split("/trial/")[0]
        for chunk in RrdReader(tmp_path / "m.rrd").stream()
        if chunk.entity_path.startswith("/cells/") and "/trial/" in chunk.entity_path
    }
    _, _, cells = outcome_matrix(DatasetView.open(out))
    assert len(players) == sum(min(len(pairs), 8) for pairs in cells.values())
    assert any(p.endswith("_repeat_1") for p in players)


def test_weight_average_and_weight_decay_change_only_what_they_say(smoke_pipeline, tmp_path):
    """``ema_decay``: the same training (the same loss log), and every checkpoint saved
    (final and snapshots) is the weights' moving average, not the weights as trained;
    ``weight_decay``: AdamW, so another training."""
    from safetensors.torch import load_file

    def trained(name: str, **params) -> tuple[list[dict], str]:
        run_stage_again(smoke_pipeline, "reacher_wtl", tmp_path / name, 1, **params)
        seed = tmp_path / name / "seed_0"
        dirs = [seed, *sorted((seed / "snapshots").glob("step_*"))]
        return [load_file(d / "model.safetensors") for d in dirs], (
            seed / "train_log.csv"
        ).read_text()

    plain, plain_log = trained("plain")
    averaged, averaged_log = trained("ema", ema_decay=0.9)
    _, decayed_log = trained("wd", weight_decay=0.5)
    assert averaged_log == plain_log
    assert decayed_log != plain_log
    assert len(plain) == len(averaged) > 1
    for as_trained, average in zip(plain, averaged, strict=True):
        assert as_trained.keys() == average.keys()
        moved = [k for k in as_trained if not torch.equal(as_trained[k], average[k])]
        assert moved and all(as_trained[k].is_floating_point() for k in moved)
