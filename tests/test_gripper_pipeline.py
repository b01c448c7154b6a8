"""The gripper state-space pipeline at the smoke preset: checkpoints, trials, results, matrix."""

import json

import numpy as np
import pytest

from env.gripper.outcomes import OUTCOMES
from pipeline.cli import main
from pipeline.episode_bank import load_episode_bank
from pipeline.meta_batches import RetrialSampler
from policies.factory import load_policy

GRIPPER_STAGES = (
    "gripper_bc",
    "gripper_mil",
    "gripper_mil_maml",
    "gripper_wtl_trial",
    "gripper_trials",
    "gripper_wtl",
    "gripper_rollouts",
    "gripper_eval",
)


def test_gripper_policies_are_the_papers_architecture(smoke_pipeline):
    config, _, paths = smoke_pipeline
    assert set(GRIPPER_STAGES) <= set(paths)
    expected = {
        "gripper_bc": ("none", "none"),
        "gripper_mil": ("temporal_conv", "none"),
        "gripper_wtl_trial": ("temporal_conv", "none"),
        "gripper_wtl": ("temporal_conv", "temporal_conv"),
    }
    for name, (demo, trial) in expected.items():
        policy = load_policy(paths[name] / "seed_0")
        cfg = policy.config
        # the K of the paper's grid (10 or 20) that stages.yaml chose for the stage
        declared = config.stages[name].params["policy_config"].get("mdn_components")
        assert (cfg.head, cfg.mdn_components, cfg.layer_norm) == ("mdn", declared, True)
        assert declared in (10, 20)
        assert (cfg.demo_embedding, cfg.trial_embedding) == (demo, trial)
        assert cfg.subsample_length == 40 and cfg.relative_action_dims == [0, 1, 2]
        # clamped to the env's action box, not the reacher's [-1, 1] (yaw spans +-pi)
        assert cfg.action_low[5] < -3.1 and cfg.action_high[5] > 3.1
    assert load_policy(paths["gripper_wtl_trial"] / "seed_0").config.sample_actions
    assert load_policy(paths["gripper_wtl"] / "seed_0").config.use_trial_success


def test_gripper_results_per_family_with_intervals(smoke_pipeline, capsys):
    config, out, paths = smoke_pipeline
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    rows = {m: r for m, r in results["gripper_state"].items() if m != "bc_sac"}  # its own test
    assert set(rows) == {"bc", "mil", "mil_maml", "wtl_trial", "wtl", "expert"}
    _, tasks = _test_tasks(paths)
    n_seeds = len(config.stages["gripper_bc"].params["seeds"])
    for method, row in rows.items():
        assert row["metric"] == "success_rate" and row["n_tasks"] == len(tasks)
        assert row["n_seeds"] == (1 if method == "expert" else n_seeds)
        families = row["per_family"]
        assert set(families) == {"button", "grasp", "slide", "pick_place"}
        assert sum(f["n_tasks"] for f in families.values()) == len(tasks)
    # every task succeeded: the interval still has width (Wilson at n_eff = the tasks)
    assert rows["expert"]["mean"] == 1.0 and rows["expert"]["ci95"][0] < 0.8
    diffs = results["differences"]["gripper_state"]
    assert {"wtl-mil", "mil-bc"} <= set(diffs) and set(diffs["wtl-mil"]["per_family"]) == set(
        rows["wtl"]["per_family"]
    )
    assert (paths["gripper_eval"] / "figure6.png").stat().st_size > 1000
    assert (paths["gripper_eval"] / "summary.rrd").stat().st_size > 1000


def test_outcome_matrix_counts_every_wtl_task_from_the_labelled_rollouts(smoke_pipeline, capsys):
    config, out, paths = smoke_pipeline
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    matrix = json.loads(capsys.readouterr().out)["outcome_matrices"]["gripper_state"]
    assert matrix["labels"] == list(OUTCOMES)
    _, tasks = _test_tasks(paths)
    n_seeds = len(config.stages["gripper_wtl"].params["seeds"])
    counts = np.array(matrix["counts"])
    assert counts.shape == (3, 3) and counts.sum() == len(tasks) * n_seeds
    # recomputed from the dataset: each re-trial's label against its trial's label
    keys = ("phase", "trial_episode_index", "outcome", "snapshot_step", "task_id")
    bank = load_episode_bank(paths["gripper_rollouts"], keys)
    final = bank.columns["snapshot_step"] == -1  # the meta-test episodes, not the curve's
    retrials = np.flatnonzero((bank.columns["phase"] == 2) & final)
    trials = bank.columns["trial_episode_index"][retrials]
    recount = np.zeros((3, 3), dtype=int)
    np.add.at(recount, (bank.columns["outcome"][trials], bank.columns["outcome"][retrials]), 1)
    np.testing.assert_array_equal(recount, counts)
    # per family: the same recount on each family's tasks
    family = {t.task_id: t.facts["family"] for t in tasks}
    of_retrial = np.array([family[t] for t in bank.columns["task_id"][retrials]])
    per_family = matrix["per_family"]
    assert set(per_family) == set(of_retrial)
    for name, rows in per_family.items():
        mine = of_retrial == name
        recount = np.zeros((3, 3), dtype=int)
        outcomes = bank.columns["outcome"]
        np.add.at(recount, (outcomes[trials[mine]], outcomes[retrials[mine]]), 1)
        np.testing.assert_array_equal(recount, rows, err_msg=name)
    # success label <=> the episode's success flag
    success = bank.columns["outcome"] == OUTCOMES.index("success")
    np.testing.assert_array_equal(success, bank.success)
    assert main(["results", "--preset", "smoke", "--out", str(out)]) == 0
    table = capsys.readouterr().out
    assert "gripper_state: WTL outcome matrix" in table and "missed_object" in table
    assert "per family: the rows above" in table
    first = sorted(per_family)[0]
    line = next(x for x in table.splitlines() if x.split()[:1] == [first])
    assert line.split()[1:] == ["/".join(map(str, row)) for row in per_family[first]]


def test_gripper_trials_carry_outcomes_and_their_conditioning_demo(smoke_pipeline):
    _, _, paths = smoke_pipeline
    trials = load_episode_bank(
        paths["gripper_trials"], ("task_id", "cond_episode_index", "policy_seed", "outcome")
    )
    # the trials' own demos stage (4 per task in the default and smoke presets)
    demos = load_episode_bank(paths["gripper_demos_4_per_task"], ("task_id",))
    cond = trials.columns["cond_episode_index"]
    np.testing.assert_array_equal(demos.columns["task_id"][cond], trials.columns["task_id"])
    assert set(np.unique(trials.columns["outcome"])) <= set(range(len(OUTCOMES)))
    # conditioned on the task's first demo (its original layout), as meta-test is, so pi_II's
    # target demos are swapped-layout ones like the re-trial's scene
    first = {t.task_id: t.episodes[0] for t in demos.tasks}
    assert [first[int(t)] for t in trials.columns["task_id"]] == cond.tolist()
    retrial = RetrialSampler(demos, trials, load_policy(paths["gripper_wtl"] / "seed_0").config, 0)
    batch = retrial.sample(32, np.random.default_rng(0))
    assert all(t not in first.values() for t in batch["_target_episode"].tolist())


def _test_tasks(paths):
    from pipeline.tasks import read_tasks

    header, tasks = read_tasks(paths["gripper_demos"])
    return header, [t for t in tasks if t.split == "meta_test"]


def test_bc_sac_success_per_trial_budget_against_wtls_one_trial(smoke_pipeline, capsys):
    from pipeline.runner import run

    config, out, paths = smoke_pipeline
    paths = run(config, out, ["gripper_bc_sac"], quiet=True, log=lambda *_: None)
    params = config.stages["gripper_sac_finetune"].params
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    row = json.loads(capsys.readouterr().out)["gripper_state"]["bc_sac"]
    assert [p["trials"] for p in row["per_budget"]] == sorted(params["budgets"])
    assert row["n_tasks"] == params["n_tasks"] and row["agents"] == params["n_tasks"]
    assert row["trials"] == max(params["budgets"]) and row["mean"] == row["per_budget"][-1]["mean"]
    # WTL's one-trial success is measured on the same tasks, every training seed
    n_seeds = len(config.stages["gripper_wtl"].params["seeds"])
    assert row["wtl_one_trial"]["episodes"] == params["n_tasks"] * n_seeds
    match = row["trials_to_match_wtl"]
    reached = [p["trials"] for p in row["per_budget"] if p["mean"] >= row["wtl_one_trial"]["mean"]]
    assert match == (reached[0] if reached else None)
    csv = paths["gripper_sac_finetune"] / "meta" / "bc_sac_episodes.csv"
    episodes = csv.read_text().splitlines()
    assert len(episodes) == 1 + params["n_tasks"] * max(params["budgets"])  # header + trials
    assert (paths["gripper_bc_sac"] / "figure9.png").stat().st_size > 1000
    assert main(["results", "--preset", "smoke", "--out", str(out)]) == 0
    assert "BC + SAC per trial budget" in capsys.readouterr().out


def test_retrial_failures_counts_each_step_of_the_task_from_the_rollouts(smoke_pipeline, capsys):
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from retrial_failures import per_episode, row_names, table, wrong_edges

    from env.gripper.outcomes import PLACED
    from env.gripper.scene import EDGES
    from pipeline.viz import DatasetView

    config, out, paths = smoke_pipeline
    root = paths["gripper_rollouts"]
    view = DatasetView.open(root)
    slots = per_episode(root, "target_slot", "first")[:, 0]
    facts = per_episode(root, "episode_facts", "last")
    rows = table(view, slots, facts)
    edges = wrong_edges(view, slots, facts)
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    matrix = results["outcome_matrices"]["gripper_state"]["per_family"]
    _, tasks = _test_tasks(paths)
    n_seeds = len(config.stages["gripper_wtl"].params["seeds"])
    for family, counts in matrix.items():
        n = sum(t.facts["family"] == family for t in tasks) * n_seeds
        assert rows[(family, "wtl")]["episodes"] == rows[(family, "mil")]["episodes"] == n
        # the re-trials after each trial outcome: the matrix's rows, their successes its last column
        for i, label in enumerate(OUTCOMES):
            after = rows.get((family, f"wtl after {label}"), {"episodes": 0, "success": 0})
            assert after["episodes"] == sum(counts[i]) and after["success"] == counts[i][2]
    for (family, name), c in rows.items():
        if family == "pick_place":  # a place counts only after the lift, a success is a place
            assert c["lifted"] >= c["placed"] >= c["success"], name
        assert c["success"] <= c["episodes"] and ("placed" in c) == (family == "pick_place")
        if family == "pick_place":  # put down but not on the demo's edge: the edges table
            assert sum(edges.get(name, {}).values()) == c["placed"] - c["success"], name
    for counts in edges.values():
        for key in counts:
            demo_edge, touched = key.split(" -> ")
            assert demo_edge not in touched.split("+"), key
    # a failed pick-and-place episode that put nothing down, made to put its object on another
    # edge than the demo's, is counted there (in each of its rows) and nowhere else
    e = next(
        e
        for e in row_names(view)
        if view.task(e).facts["family"] == "pick_place" and not facts[e, PLACED].any()
    )
    demo_edge = view.task(e).facts["edge"]
    other = next(edge for edge in EDGES if edge != demo_edge)
    doctored = facts.copy()
    doctored[e, PLACED.start + int(slots[e]) * len(EDGES) + EDGES.index(other)] = 1.0
    after = wrong_edges(view, slots, doctored)
    key = f"{demo_edge} -> {other}"
    for name in row_names(view)[e]:
        assert after[name][key] == edges.get(name, {}).get(key, 0) + 1
    total = [sum(sum(c.values()) for c in t.values()) for t in (edges, after)]
    assert total[1] == total[0] + len(row_names(view)[e])


def test_edge_probe_reads_the_demos_edge_from_the_demo_part_of_the_context(smoke_pipeline):
    """benchmarks/edge_probe.py: the probe scores 1 on separable classes and 0 on shifted
    labels; the embedding it probes is the demo part of pi_II's context (the same whatever
    trial it is given), and the demo's last state tells the edge on meta-train."""
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from edge_probe import demo_embeddings, last_states, pick_place_demos, probe_accuracy

    from policies.contextual.context import demo_context, to_tensors, trial_context

    g = np.random.default_rng(0)
    labels = np.arange(80) % 4
    x = np.eye(4)[labels] * 3 + g.normal(0, 0.1, (80, 4))
    assert probe_accuracy((x, labels), [(x, labels), (x, (labels + 1) % 4)]) == [1.0, 0.0]

    _, _, paths = smoke_pipeline
    bank = load_episode_bank(paths["gripper_demos"])
    demos = pick_place_demos(bank)
    episodes, edges = demos["meta_train"]
    assert len(episodes) and set(edges) <= {0, 1, 2, 3}
    train = (last_states(bank, episodes), edges)
    assert probe_accuracy(train, [train]) == [1.0]
    policy = load_policy(paths["gripper_wtl"] / "seed_0")
    embedding = demo_embeddings(policy, bank, episodes)
    assert embedding.shape == (len(episodes), policy.config.embedding_dim)
    # the demo part does not see the trial: given other trials, the same numbers
    other = bank.subset(episodes[::-1])
    batch = {**demo_context(policy.config, bank.subset(episodes))}
    batch.update(trial_context(policy.config, other))
    batch["trial.success"] = -np.ones(len(episodes), dtype=np.float32)
    context = policy.embed_context(to_tensors(batch, "cpu")).detach().numpy()
    np.testing.assert_allclose(context[:, : embedding.shape[1]], embedding, rtol=1e-5, atol=1e-6)
    assert not np.allclose(context[:, embedding.shape[1] :], 0)


def test_trial_signal_reads_the_placed_edge_apart_from_the_object():
    """benchmarks/trial_signal.py's placement: which object went down, and on which edge."""
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from trial_signal import placement

    from env.gripper.outcomes import PLACED
    from env.gripper.scene import EDGES
    from env.gripper.tasks import GripperTask

    task = GripperTask("pick_place", 2, 0, demo_slot=1, layout_seed=0, edge="left")

    def put(*placed: tuple[int, str]) -> np.ndarray:
        facts = np.zeros(PLACED.stop)
        for slot, edge in placed:
            facts[PLACED.start + slot * len(EDGES) + EDGES.index(edge)] = 1.0
        return facts

    assert placement(task, put()) == "nothing placed"
    assert placement(task, put((1, "left"))) == "right object, demo's edge"
    assert placement(task, put((1, "near"))) == "right object, other edge"
    assert placement(task, put((0, "left"))) == "other object, demo's edge"
    assert placement(task, put((0, "right"))) == "other object, other edge"
    assert placement(task, put((0, "left"), (1, "far"))) == "right object, other edge"


def test_trial_signal_reproduces_the_stage_and_gives_the_expert_the_trials_layouts(
    smoke_pipeline,
):
    """benchmarks/trial_signal.py re-runs Algorithm 2 as the rollouts stage ran it (pi_II's
    re-trials succeed and fail in the dataset's order), and ``--given expert`` runs the expert
    where pi_I's trials ran (the same first observation, task by task), succeeding;
    ``--given expert_demo`` puts those episodes in the demos' place, task by task."""
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from trial_signal import METHODS, demos_in_trial_layout, expert_trials, inputs_of, per_seed

    from pipeline.meta_test import run_meta_test
    from pipeline.stages.meta_test_rollouts import _setting, _uses_images
    from pipeline.viz import DatasetView, trial_pairs

    _, _, paths = smoke_pipeline
    root = paths["gripper_rollouts"]
    inputs, params = inputs_of(root)
    setting = _setting(params, inputs, _uses_images(inputs, METHODS))
    view = DatasetView.open(root)
    stored = [bool(view.bank.success[r]) for _, r in trial_pairs(view)]
    rerun = []
    try:
        for policies, seeds in per_seed(inputs, params, setting.demos.task_ids, METHODS):
            run = run_meta_test(
                setting.suite, setting.envs, setting.demos, policies, seeds, include_expert=False
            )
            rerun += [bool(e.success) for e in run.episodes["wtl"]]
            expert = expert_trials(setting, seeds)
            for trial, shown in zip(run.episodes["wtl_trial"], expert, strict=True):
                np.testing.assert_array_equal(trial.observations[0], shown.observations[0])
            assert all(e.success for e in expert)
            shown = demos_in_trial_layout(setting, seeds)
            assert shown.facts == setting.demos.facts
            np.testing.assert_array_equal(shown.task_ids, setting.demos.task_ids)
            for i, e in enumerate(expert):
                np.testing.assert_array_equal(shown.episodes.lengths[i], e.length)
                first = shown.episodes.states[i, 0]
                assert not np.array_equal(first, setting.demos.episodes.states[i, 0])
                np.testing.assert_allclose(first, e.observations[0][: first.shape[-1]])
    finally:
        setting.envs.close()
    assert rerun == stored and len(stored) > 0


def test_trial_choices_counts_the_trials_of_both_datasets(smoke_pipeline, capsys):
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from trial_choices import choices

    from pipeline.viz import DatasetView

    _, out, paths = smoke_pipeline
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    matrix = json.loads(capsys.readouterr().out)["outcome_matrices"]["gripper_state"]
    rollouts = choices(DatasetView.open(paths["gripper_rollouts"]))
    # the held-out trials are the outcome matrix's rows: per family and in all
    for family, counts in [*matrix["per_family"].items(), ("all", matrix["counts"])]:
        got = rollouts[("meta_test", family)]
        assert [got[label] for label in OUTCOMES] == [sum(row) for row in counts], family
    # the trials dataset: every episode, by its own outcome column
    trials = load_episode_bank(paths["gripper_trials"], ("outcome",))
    got = choices(DatasetView.open(paths["gripper_trials"]))[("meta_train", "all")]
    expected = np.bincount(trials.columns["outcome"], minlength=len(OUTCOMES))
    assert [got[label] for label in OUTCOMES] == expected.tolist()


def test_meta_test_subsampling_reruns_the_stages_episodes_and_spreads_short_ones(smoke_pipeline):
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from acting_variants import sticky_components, successes_under
    from meta_test_subsampling import ORIGINAL, interior_spread, spread_everywhere, successes

    from pipeline.scoring import Grids
    from pipeline.viz import DatasetView

    _, _, paths = smoke_pipeline
    view = DatasetView.open(paths["gripper_rollouts"])
    grids = Grids(view.bank, view.suite)
    rerun = successes(paths["gripper_rollouts"], {"original": ORIGINAL})["original"]
    assert set(rerun) == {"mil", "wtl_trial", "wtl"}
    for m, got in rerun.items():  # the stage's own episodes, task by task and seed by seed
        np.testing.assert_array_equal(got, grids.grid(m)[0])
    # acting_variants' sticky components at R = 1 are the most probable one every step:
    # the stage's episodes again, through the patched head and batch policy
    sticky = successes_under(paths["gripper_rollouts"], {"R1": lambda: sticky_components(1.0)})
    for m, got in sticky["R1"].items():
        np.testing.assert_array_equal(got, grids.grid(m)[0])
    steps = spread_everywhere(np.array([5, 60]), 40)
    # a short episode: first and last kept, every step shown evenly (the ends half as often,
    # as training's draw shows them once each against ~U / T for an interior step), in order
    assert steps[0, 0] == 0 and steps[0, -1] == 4
    assert np.bincount(steps[0]).tolist() == [5, 10, 10, 10, 5]
    assert np.all(np.diff(steps[0]) >= 0)
    np.testing.assert_array_equal(steps[1], ORIGINAL(np.array([5, 60]), 40)[1])  # long: as before
    # Algorithm 3's expectation: the ends once each, U - 2 steps evenly over the interior
    counts = np.bincount(interior_spread(np.array([12]), 40)[0])
    assert counts[0] == counts[-1] == 1 and counts[1:-1].sum() == 38 and counts[1:-1].min() >= 3
    np.testing.assert_array_equal(interior_spread(np.array([2]), 40), spread_everywhere([2], 40))
    # training's random draw is left alone
    rng_a, rng_b = np.random.default_rng(0), np.random.default_rng(0)
    np.testing.assert_array_equal(spread_everywhere([30], 40, rng_a), ORIGINAL([30], 40, rng_b))
    np.testing.assert_array_equal(interior_spread([30], 40, rng_a), ORIGINAL([30], 40, rng_b))


def test_retrial_with_an_init_starts_each_seed_from_that_seeds_checkpoint(smoke_pipeline, tmp_path):
    """train_retrial's optional ``init``: pi_II seed s starts from seed s of MIL's
    checkpoints (at a learning rate too small to move it, the saved weights are MIL's in
    every shared parameter and zero for the trial's inputs); an init that lacks a seed or
    whose network does not fit is a clear error."""
    import shutil

    import pytest
    import torch
    from conftest import run_stage_again

    from pipeline.checkpoints import seed_paths
    from policies.contextual.warm_start import ACTOR_INPUT

    def weights(path):
        return dict(load_policy(path).named_parameters())

    config, _, paths = smoke_pipeline
    # pi_II runs as declared: its embeddings and MIL's have one width in the default (64-D)
    widths = [
        config.stages[n].params["policy_config"]["embedding_dim"]
        for n in ("gripper_wtl", "gripper_mil")
    ]
    assert widths[0] == widths[1], widths
    mil = seed_paths(paths["gripper_mil"])
    out = tmp_path / "warm"
    run_stage_again(smoke_pipeline, "gripper_wtl", out, 1, {"init": paths["gripper_mil"]}, lr=1e-12)
    retrial = seed_paths(out)
    assert set(retrial) == set(mil) == {0, 1}
    for seed, path in retrial.items():
        own, source = weights(path), weights(mil[seed])
        for name, value in source.items():
            part = own[name][:, : value.shape[1]] if name == ACTOR_INPUT else own[name]
            torch.testing.assert_close(part, value, atol=1e-8, rtol=0)
        inputs = source[ACTOR_INPUT].shape[1]
        assert own[ACTOR_INPUT][:, inputs:].abs().max() < 1e-8  # the trial's columns
    # seed 1 did not start from MIL's seed 0
    first = weights(mil[0])[ACTOR_INPUT]
    assert not torch.allclose(weights(retrial[1])[ACTOR_INPUT][:, : first.shape[1]], first)
    # an init without pi_II's seed 1; the default preset's pi_I (32-D embeddings and 20 MDN
    # components against pi_II's 64 and 10), no network to start from
    only_seed_0 = tmp_path / "mil_seed_0"
    shutil.copytree(mil[0], only_seed_0 / mil[0].name)
    bad = [
        (only_seed_0, r"init: .*mil_seed_0 has no seed 1 \(it has \[0\]\)"),
        (
            paths["gripper_wtl_trial"],
            r"warm start: parameter 'demo_embedding\.fc\.4\.weight' is \(32, 100\) in the "
            r"source and \(64, 100\) in the policy",
        ),
    ]
    for init, error in bad:
        with pytest.raises(ValueError, match=error):
            out = tmp_path / f"from_{init.name}"
            run_stage_again(smoke_pipeline, "gripper_wtl", out, 1, {"init": init})


def test_first_run_scores_repeat_zero_as_the_scoring_stage_does(smoke_pipeline, capsys):
    import sys

    from conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from first_run import first_run

    from pipeline.scoring import Grids
    from pipeline.viz import DatasetView

    config, out, paths = smoke_pipeline
    assert config.stages["gripper_rollouts"].params.get("repeats", 1) == 1
    assert main(["results", "--preset", "smoke", "--out", str(out), "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    # a 1-run dataset is its own repeat 0: every mean, interval and difference of the stage
    got = first_run(
        paths["gripper_rollouts"], seed=config.stages["gripper_eval"].params.get("seed", 0)
    )
    for name, row in got["methods"].items():
        assert (row["mean"], row["ci95"]) == tuple(
            results["gripper_state"][name][k] for k in ("mean", "ci95")
        ), name
    assert got["differences"] == results["differences"]["gripper_state"]
    # a later run's final episodes leave every grid of the first run, and only those
    view = DatasetView.open(paths["gripper_rollouts"])
    rows = Grids(view.bank, view.suite, runs=1).episodes("wtl")
    assert len(rows) > 0
    view.bank.columns["repeat_index"] = view.bank.columns["repeat_index"].copy()
    view.bank.columns["repeat_index"][rows] = 1
    first = Grids(view.bank, view.suite, runs=1)
    assert len(first.episodes("wtl")) == 0
    assert len(first.episodes("mil")) > 0
    assert len(Grids(view.bank, view.suite).episodes("wtl")) == len(rows)
    with pytest.raises(ValueError, match="runs must be >= 1"):
        Grids(view.bank, view.suite, runs=0)
    del view.bank.columns["repeat_index"]  # a bank loaded without the column
    with pytest.raises(ValueError, match="runs=1 needs the rollouts' 'repeat_index' column"):
        Grids(view.bank, view.suite, runs=1)
