"""BC + SAC (paper Table 1, appendix C.4): RL fine-tuning of the BC policy per meta-test
task, measured after each trial budget.

Per meta-test task of a subset, per BC seed and agent: SAC (Stable-Baselines3) from the BC
actor on the task's sparse reward (pipeline.bc_sac), the deterministic actor's success
measured on the same held-out episodes of the task after each trial budget. Writes every
agent's success per budget (``meta/bc_sac_runs.json``) and every training episode's success
(``meta/bc_sac_episodes.csv``); ``score_bc_sac`` compares them with WTL's one trial.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Annotated

from pipeline.bc_sac import SACSettings, finetune_on_task
from pipeline.checkpoints import seed_paths
from pipeline.methods import method
from pipeline.registry import stage
from pipeline.seeds import small_seed, stream_seed
from pipeline.suites import get_suite
from pipeline.tasks import Split, read_tasks
from pipeline.typecheck import Count, Distinct, NonEmpty, Positive, Seeds
from pipeline.workers import map_jobs

RUNS_FILE = "bc_sac_runs.json"


@dataclass
class FinetuneSACParams(SACSettings):
    """SAC's own settings (``SACSettings``: lr, batch, buffer, gamma, tau, entropy...) and:"""

    split: Split = "meta_test"
    n_tasks: Count = 8  # the subset: taken in turn from each task group (family), in task order
    budgets: Annotated[list[Count], NonEmpty(), Distinct()] = field(
        default_factory=lambda: [0, 1, 3, 10, 30, 100, 300, 500]
    )
    bc_seeds: Seeds = field(default_factory=lambda: [0])
    agents_per_task: Positive = 1  # SAC agents per task and BC seed (the paper: 4)
    eval_episodes: Positive = 10  # held-out episodes of the task measured after each budget
    # agents train side by side in up to 2 x workers processes (one torch thread each)
    workers: Positive = 2
    seed: Count = 0


@stage(
    "finetune_sac",
    params=FinetuneSACParams,
    output="results",
    inputs=("demos", "bc"),
)
def finetune_sac(params: FinetuneSACParams, ctx) -> None:
    header, records = read_tasks(ctx.inputs["demos"])
    suite = get_suite(header["env_id"])
    if suite.metric != "success_rate":
        raise ValueError(f"finetune_sac: {suite.env_id} has no success signal to fine-tune on")
    tasks = task_subset([r for r in records if r.split == params.split], suite, params.n_tasks)
    if not tasks:
        raise ValueError(f"finetune_sac.split: no {params.split!r} tasks in the demos dataset")
    checkpoints = seed_paths(ctx.inputs["bc"])
    missing = [s for s in params.bc_seeds if s not in checkpoints]
    if missing:
        raise ValueError(f"finetune_sac.bc_seeds: {missing} not in {sorted(checkpoints)}")
    settings = SACSettings(**{f.name: getattr(params, f.name) for f in fields(SACSettings)})
    jobs = [
        {
            "checkpoint": str(checkpoints[bc_seed]),
            "env_id": suite.env_id,
            "facts": task.facts,
            "budgets": list(params.budgets),
            "eval_seeds": [
                stream_seed("bc_sac_eval", params.seed, task.task_id, e)
                for e in range(params.eval_episodes)
            ],
            "seed": small_seed("bc_sac_agent", params.seed, task.task_id, bc_seed, agent),
            "settings": asdict(settings),
            "key": (task.task_id, bc_seed, agent),
            "workers": params.workers,
        }
        for task in tasks
        for bc_seed in params.bc_seeds
        for agent in range(params.agents_per_task)
    ]
    bar = ctx.progress(len(jobs), "BC + SAC agents", unit="agent")
    # each agent is seeded on its own: in this process, side by side in up to twice
    # `workers` processes, or as Ray tasks under `--executor ray` (workers.map_jobs)
    runs = map_jobs(
        _finetune_job, [(job,) for job in jobs], params.workers, lambda n, **_: bar.update(n)
    )

    (ctx.output / "meta").mkdir(parents=True, exist_ok=True)
    body = {
        "env_id": suite.env_id,
        "split": params.split,
        "budgets": sorted(set(params.budgets)),
        "runs": [
            {"key": list(r["key"]), "success_at_budget": r["success_at_budget"]} for r in runs
        ],
    }
    (ctx.output / "meta" / RUNS_FILE).write_text(json.dumps(body, indent=1) + "\n")
    _write_episodes(ctx.output / "meta" / "bc_sac_episodes.csv", runs)


def task_subset(tasks: list, suite, n_tasks: int) -> list:
    """``n_tasks`` tasks taken in turn from each task group, in task order (0: all)."""
    if n_tasks <= 0 or n_tasks >= len(tasks):
        return tasks
    by_group: dict[str, list] = {}
    for task in tasks:
        by_group.setdefault(suite.group_of(task.facts), []).append(task)
    picked, queues = [], [list(q) for q in by_group.values()]
    while len(picked) < n_tasks:
        for queue in queues:
            if queue and len(picked) < n_tasks:
                picked.append(queue.pop(0))
    return sorted(picked, key=lambda t: t.task_id)


def _finetune_job(job: dict, progress: Callable[..., None]) -> dict:
    import torch

    from policies.factory import load_policy

    if job["workers"] > 1:
        torch.set_num_threads(1)  # the pool's processes share the cores
    suite = get_suite(job["env_id"])
    out = finetune_on_task(
        load_policy(Path(job["checkpoint"]), method("bc").policy_type, "cpu"),
        job["env_id"],
        suite.task_from_facts(job["facts"]),
        job["budgets"],
        job["eval_seeds"],
        job["seed"],
        SACSettings(**job["settings"]),
    )
    progress(1)
    return {"key": job["key"], **out}


def _write_episodes(path: Path, runs: list[dict]) -> None:
    with path.open("w", newline="") as f:
        out = csv.writer(f)
        out.writerow(["task_id", "bc_seed", "agent", "episode", "success"])
        for run in runs:
            task_id, bc_seed, agent = run["key"]
            for i, success in enumerate(run["training_episode_success"]):
                out.writerow([task_id, bc_seed, agent, i + 1, int(success)])
