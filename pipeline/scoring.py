"""Meta-test results from a rollouts dataset: per method its (task, seed) grid of final
episodes, the rows of the results table, paired differences and the learning curve."""

from __future__ import annotations

import numpy as np

from pipeline.episode_bank import EpisodeBank
from pipeline.methods import BY_CODE, DIFFERENCES, order
from pipeline.statistics import interval, paired_difference
from pipeline.suites import Suite

FINAL = -1  # the rollouts' `snapshot_step` of the final checkpoints
ROLLOUT_COLUMNS = ("task_id", "method", "policy_seed", "snapshot_step")  # what Grids reads
RUN_COLUMN = "repeat_index"  # what Grids(runs=N) reads besides


class Grids:
    """Per method, the metric of its final episodes as a (task, seed) grid; where Algorithm 2
    ran several times per task and seed (the rollouts' ``repeats``), a cell is their mean.
    ``runs``: only the first ``runs`` of them (``repeat_index < runs``; 1 is the paper's one
    run, set beside a 1-run result); None, all."""

    def __init__(self, bank: EpisodeBank, suite: Suite, runs: int | None = None):
        if runs is not None and runs < 1:
            raise ValueError(f"Grids: runs must be >= 1 (or None for all), got {runs}")
        if runs is not None and RUN_COLUMN not in bank.columns:
            raise ValueError(f"Grids: runs={runs} needs the rollouts' {RUN_COLUMN!r} column")
        self.runs = runs
        self.metric = suite.metric
        self.success = bank.success.astype(float)
        self.values = bank.returns if self.metric == "return" else self.success
        self.columns = bank.columns
        self.tasks = sorted({int(t) for t in bank.columns["task_id"]})
        self.facts = {t.task_id: t.facts for t in bank.tasks}
        self.groups = {t: suite.group_of(self.facts[t]) for t in self.tasks}
        codes = np.unique(bank.columns["method"])
        self.methods = sorted((BY_CODE[int(c)].name for c in codes), key=order)
        self._code = {BY_CODE[int(c)].name: int(c) for c in codes}

    def episodes(self, method: str, step: int = FINAL) -> np.ndarray:
        c = self.columns
        kept = (c["method"] == self._code[method]) & (c["snapshot_step"] == step)
        if self.runs is not None:
            kept &= np.asarray(c[RUN_COLUMN]) < self.runs
        return np.flatnonzero(kept)

    def grid(
        self, method: str, step: int = FINAL, of: np.ndarray | None = None
    ) -> tuple[np.ndarray, list[int], list[int]]:
        """(values[task, seed], tasks, seeds) of ``method``'s episodes at ``step`` (``of``:
        per-episode values other than the metric's)."""
        of = self.values if of is None else of
        rows = self.episodes(method, step)
        tasks = sorted({int(t) for t in self.columns["task_id"][rows]})
        seeds = sorted({int(s) for s in self.columns["policy_seed"][rows]})
        t_index = {t: i for i, t in enumerate(tasks)}
        s_index = {s: j for j, s in enumerate(seeds)}
        cells = (
            [t_index[int(t)] for t in self.columns["task_id"][rows]],
            [s_index[int(s)] for s in self.columns["policy_seed"][rows]],
        )
        total, count = np.zeros((2, len(tasks), len(seeds)))
        np.add.at(total, cells, of[rows])
        np.add.at(count, cells, 1)
        if (count == 0).any():
            raise ValueError(f"{method}: not every task has an episode of every seed")
        if (count != count.flat[0]).any():  # a mean of unequal repeats would weight cells
            raise ValueError(
                f"{method}: tasks and seeds have unequal numbers of episodes "
                f"({int(count.min())} to {int(count.max())})"
            )
        return total / count, tasks, seeds

    def repeats(self, method: str, step: int = FINAL) -> int:
        """Episodes per (task, seed) cell of ``method``'s grid at ``step``."""
        c, rows = self.columns, self.episodes(method, step)
        cells = set(zip(c["task_id"][rows].tolist(), c["policy_seed"][rows].tolist(), strict=True))
        return len(rows) // max(len(cells), 1)

    def steps(self, method: str) -> list[int]:
        rows = self.columns["method"] == self._code[method]
        return sorted({int(s) for s in self.columns["snapshot_step"][rows]} - {FINAL})


def score_table(grids: Grids, group_name: str, replicates: int, rng) -> tuple[dict, dict]:
    """(the results table's rows, its paired differences), drawn from ``rng`` in that order:
    the scoring stage's figures for the same grids and bootstrap stream."""
    table = method_rows(grids, group_name, replicates, rng)
    return table, differences(grids, group_name, replicates, rng)


def method_rows(grids: Grids, group_name: str, replicates: int, rng) -> dict:
    table = {}
    for name in grids.methods:
        values, tasks, seeds = grids.grid(name)
        repeats = grids.repeats(name)
        groups = np.array([grids.groups[t] for t in tasks])
        table[name] = {
            "metric": grids.metric,
            **interval(values, grids.metric, replicates, rng, repeats),
            "n_tasks": len(tasks),
            "n_seeds": len(seeds),
            "repeats": repeats,
            "per_seed": {str(s): float(values[:, j].mean()) for j, s in enumerate(seeds)},
            "success_rate": float(grids.grid(name, of=grids.success)[0].mean()),
            f"per_{group_name}": {
                g: {
                    **interval(values[groups == g], grids.metric, replicates, rng, repeats),
                    "n_tasks": int((groups == g).sum()),
                    "n_seeds": len(seeds),
                }
                for g in sorted(set(groups))
            },
        }
    return table


def differences(grids: Grids, group_name: str, replicates: int, rng) -> dict:
    """Paired differences (methods.DIFFERENCES) on the tasks and seeds both were run on."""
    out = {}
    for a, b in DIFFERENCES:
        if a not in grids.methods or b not in grids.methods:
            continue
        (va, tasks, seeds_a), (vb, _, seeds_b) = grids.grid(a), grids.grid(b)
        if seeds_a != seeds_b:
            continue
        groups = np.array([grids.groups[t] for t in tasks])
        out[f"{a}-{b}"] = {
            **paired_difference(va, vb, replicates, rng),
            f"per_{group_name}": {
                g: paired_difference(va[groups == g], vb[groups == g], replicates, rng)
                for g in sorted(set(groups))
            },
        }
    return out


def learning_curves(grids: Grids, replicates: int, rng) -> dict:
    curves = {}
    for name in grids.methods:
        points = {}
        for step in grids.steps(name):
            values, tasks, seeds = grids.grid(name, step)
            points[str(step)] = {
                **interval(values, grids.metric, replicates, rng),
                "n_tasks": len(tasks),
                "n_seeds": len(seeds),
            }
        if points:
            curves[name] = points
    return curves
