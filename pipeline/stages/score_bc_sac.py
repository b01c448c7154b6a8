"""BC + SAC against WTL's one trial (paper Table 1, Figure 9): each trial budget's success
over the fine-tuned agents, with its interval, and the first budget that reaches WTL's
one-trial success on the same tasks (from the meta-test rollouts)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np

from pipeline.episode_bank import load_episode_bank
from pipeline.plots import trial_budget_plot
from pipeline.registry import stage
from pipeline.results import RESULTS_FILE, results_key
from pipeline.scoring import ROLLOUT_COLUMNS, Grids
from pipeline.seeds import stream_rng
from pipeline.stages.finetune_sac import RUNS_FILE
from pipeline.statistics import REPLICATES, interval
from pipeline.suites import get_suite
from pipeline.typecheck import AtLeast, Count


@dataclass
class ScoreBCSACParams:
    replicates: Annotated[int, AtLeast(100)] = REPLICATES
    seed: Count = 0  # the bootstrap's resampling stream


@stage("score_bc_sac", params=ScoreBCSACParams, output="results", inputs=("finetune", "rollouts"))
def score_bc_sac(params: ScoreBCSACParams, ctx) -> None:
    body = json.loads((ctx.inputs["finetune"] / "meta" / RUNS_FILE).read_text())
    suite = get_suite(body["env_id"])
    runs = [
        {
            "key": tuple(r["key"]),
            "success_at_budget": {int(b): v for b, v in r["success_at_budget"].items()},
        }
        for r in body["runs"]
    ]
    rng = stream_rng("bootstrap", params.seed)
    tasks = sorted({run["key"][0] for run in runs})
    wtl = wtl_one_trial(ctx.inputs["rollouts"], tasks, params.replicates, rng)
    row = budget_summary(runs, body["budgets"], wtl, params.replicates, rng)
    (ctx.output / "meta").mkdir(parents=True, exist_ok=True)
    (ctx.output / "meta" / RESULTS_FILE).write_text(
        json.dumps({results_key(suite): {"bc_sac": row}}, indent=2) + "\n"
    )
    trial_budget_plot(
        row,
        ctx.output / "figure9.png",
        title=f"{results_key(suite)}: BC + SAC on {len(tasks)} {body['split']} tasks "
        "vs WTL's one trial",
    )


def wtl_one_trial(rollouts: Path, task_ids: list[int], replicates: int, rng) -> dict:
    """WTL's re-trial success (after one demo and one trial) on the same tasks, every
    training seed, from the meta-test rollouts dataset."""
    bank = load_episode_bank(rollouts, extra=ROLLOUT_COLUMNS)
    grids = Grids(bank, get_suite(bank.header["env_id"]))
    values, tasks, seeds = grids.grid("wtl")
    keep = np.isin(tasks, task_ids)
    if not keep.any():
        raise ValueError(f"{rollouts}: no WTL re-trials of tasks {task_ids}")
    return {
        **interval(values[keep], "success_rate", replicates, rng, grids.repeats("wtl")),
        "n_tasks": int(keep.sum()),
        "n_seeds": len(seeds),
        "episodes": int(values[keep].size),
    }


def budget_summary(runs: list[dict], budgets: list[int], wtl: dict, replicates: int, rng) -> dict:
    """Success per trial budget as a (task, agent) grid (an agent: one BC seed's SAC run);
    the headline is the largest budget; ``trials_to_match_wtl`` the smallest budget whose
    mean reaches WTL's."""
    tasks = sorted({run["key"][0] for run in runs})
    agents = sorted({run["key"][1:] for run in runs})
    per_budget = []
    for budget in sorted(set(budgets)):
        values = np.zeros((len(tasks), len(agents)))
        for run in runs:
            task, agent = tasks.index(run["key"][0]), agents.index(run["key"][1:])
            values[task, agent] = run["success_at_budget"][budget]
        row = interval(values, "success_rate", replicates, rng)
        per_budget.append({"trials": budget, **row, "n_tasks": len(tasks), "n_seeds": len(agents)})
    reached = [b["trials"] for b in per_budget if b["mean"] >= wtl["mean"]]
    headline = per_budget[-1]
    return {
        **headline,
        "metric": "success_rate",
        "trials": headline["trials"],
        "agents": len(runs),
        "per_budget": per_budget,
        "wtl_one_trial": wtl,
        "trials_to_match_wtl": reached[0] if reached else None,
    }
