"""Reading and printing the results files the evaluate stages write."""

from __future__ import annotations

import json
from pathlib import Path

from pipeline.config import PipelineConfig
from pipeline.lineage import complete_versions, is_complete, version_dir

RESULTS_FILE = "wtl_results.json"
SECTIONS = ("curves", "outcome_matrices")  # per-suite extras beside the method tables
ORDER = ("bc", "mil", "mil_maml", "wtl_trial", "wtl", "bc_sac", "expert")
LABELS = {
    "bc": "BC",
    "mil": "MIL",
    "mil_maml": "MIL (MAML)",
    "wtl_trial": "WTL trial (Phase I)",
    "wtl": "WTL (Phase II)",
    "bc_sac": "BC + SAC",
    "expert": "expert",
}


def collect_results(config: PipelineConfig, out: Path, notes: list[str] | None = None) -> dict:
    """Merge the results files of the evaluate-type stages of ``config``.

    Uses each stage's current version; where that is not materialised but an older version
    is, uses the newest one and adds a line saying so to ``notes``.
    """
    from pipeline.runner import stage_versions

    merged: dict = {}
    for name, facts in stage_versions(config).items():
        path = version_dir(Path(out), name, facts["version"])
        if not is_complete(path):
            older = [
                p
                for p, _ in complete_versions(Path(out), name)
                if (p / "meta" / RESULTS_FILE).is_file()
            ]
            if not older:
                continue
            path = older[0]
            if notes is not None:
                notes.append(
                    f"{name}: showing version {path.name}, not the current "
                    f"{facts['version']} (stale; `wtl status` says why)"
                )
        results = path / "meta" / RESULTS_FILE
        if results.is_file():
            # per suite, methods from every stage (e.g. bc_sac beside the evaluation's)
            for key, value in json.loads(results.read_text()).items():
                merged.setdefault(key, {}).update(value)
    return merged


def format_table(results: dict) -> str:
    lines = []
    for suite, methods in results.items():
        if suite in SECTIONS:
            continue
        metric = next(iter(methods.values()))["metric"]
        lines.append(f"{suite}: meta-test {metric} (mean, 95% CI over tasks x seeds)")
        lines.append(f"  {'method':<22}{'mean':>10}  {'95% CI':<22}{'tasks':>6}{'seeds':>6}")
        for method in sorted(methods, key=lambda m: ORDER.index(m) if m in ORDER else 99):
            row = methods[method]
            lo, hi = row["ci95"]
            ci = f"[{lo:.3f}, {hi:.3f}]"
            label = LABELS.get(method, method)
            if "trials" in row:  # a trial budget's success (BC + SAC)
                label = f"{label}, {row['trials']} trials"
            lines.append(
                f"  {label:<22}{row['mean']:>10.3f}  {ci:<22}{row['n_tasks']:>6}{row['n_seeds']:>6}"
            )
        lines += format_trial_budgets(suite, methods.get("bc_sac")) + [""]
    for suite, matrix in results.get("outcome_matrices", {}).items():
        lines += format_matrix(suite, matrix) + [""]
    return "\n".join(lines).rstrip()


def format_matrix(suite: str, matrix: dict) -> list[str]:
    """The WTL outcome matrix (paper Table 3): rows Phase I, columns Phase II."""
    labels, counts = matrix["labels"], matrix["counts"]
    width = max(len(label) for label in labels) + 2
    lines = [f"{suite}: WTL outcome matrix, rows = {matrix['rows']}, columns = {matrix['columns']}"]
    lines.append("  " + " " * width + "".join(f"{label:>{width}}" for label in labels))
    for label, row in zip(labels, counts, strict=True):
        lines.append(f"  {label:<{width}}" + "".join(f"{c:>{width}}" for c in row))
    return lines


def format_trial_budgets(suite: str, row: dict | None) -> list[str]:
    """BC + SAC's success per trial budget against WTL's one trial (paper Table 1)."""
    if not row:
        return []
    wtl = row["wtl_one_trial"]
    match = row["trials_to_match_wtl"]
    lines = [
        f"{suite}: BC + SAC per trial budget ({row['n_tasks']} tasks, {row['agents']} agents); "
        f"WTL after one trial on these tasks {wtl['mean']:.3f} "
        f"[{wtl['ci95'][0]:.3f}, {wtl['ci95'][1]:.3f}]"
    ]
    for point in row["per_budget"]:
        lo, hi = point["ci95"]
        lines.append(f"  {point['trials']:>6} trials {point['mean']:>8.3f}  [{lo:.3f}, {hi:.3f}]")
    lines.append(
        f"  reaches WTL's one-trial success after {match} trials"
        if match is not None
        else f"  below WTL's one-trial success at every budget up to {row['trials']} trials"
    )
    return lines
