"""The results files the scoring stages write: their naming, merging and printing."""

from __future__ import annotations

import json
from pathlib import Path

from pipeline.config import PipelineConfig
from pipeline.lineage import complete_versions, is_complete, version_dir
from pipeline.methods import label, order

RESULTS_FILE = "wtl_results.json"
# per-suite sections beside the method tables
SECTIONS = ("differences", "curves", "outcome_matrices")


def results_key(suite, sees: str = "state") -> str:
    """A suite's key in results files: its name, and for suites with a camera what the
    policies saw: ``gripper_state``, ``gripper_vision`` (the camera frames) or
    ``gripper_keypoints`` (the frames through a frozen keypoint encoder)."""
    if not suite.has_camera:
        return suite.name
    return f"{suite.name}_{sees}"


def collect_results(config: PipelineConfig, out: Path, notes: list[str] | None = None) -> dict:
    """Merge the results files of the results-writing stages of ``config``.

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
        first = next(iter(methods.values()))
        metric = first["metric"]
        group_key = next((k for k in first if k.startswith("per_") and k != "per_seed"), None)
        groups = sorted(first.get(group_key, {})) if group_key else []
        repeats = first.get("repeats", 1)  # Algorithm 2's runs per task and seed
        lines.append(
            f"{suite}: {metric} (mean, 95% CI: bootstrap over tasks x seeds)"
            + (f"; {repeats} episodes per task and seed" if repeats > 1 else "")
            + (f"; then per {group_key[4:]}" if groups else "")
        )
        head = f"  {'method':<22}{'mean':>9}  {'95% CI':<18}{'tasks':>6}{'seeds':>6}"
        lines.append(head + "".join(f"{g[:12]:>13}" for g in groups))
        for method in sorted(methods, key=order):
            row = methods[method]
            lo, hi = row["ci95"]
            name = label(method)
            if "trials" in row:  # a trial budget's success (BC + SAC)
                name = f"{name}, {row['trials']} trials"
            per = row.get(group_key, {}) if group_key else {}
            lines.append(
                f"  {name:<22}{row['mean']:>9.3f}  {f'[{lo:.3f}, {hi:.3f}]':<18}"
                f"{row['n_tasks']:>6}{row['n_seeds']:>6}"
                + "".join(f"{per[g]['mean']:>13.3f}" if g in per else f"{'':>13}" for g in groups)
            )
        lines += format_differences(suite, results.get("differences", {}).get(suite, {}))
        lines += format_trial_budgets(suite, methods.get("bc_sac")) + [""]
    for suite, matrix in results.get("outcome_matrices", {}).items():
        lines += format_matrix(suite, matrix) + [""]
    return "\n".join(lines).rstrip()


def format_differences(suite: str, diffs: dict) -> list[str]:
    """Paired differences on the same tasks and seeds; a claim where the interval excludes 0."""
    if not diffs:
        return []
    lines = [f"{suite}: paired differences (same tasks and seeds; bootstrap 95% CI)"]
    for name, row in diffs.items():
        a, b = name.split("-")
        lo, hi = row["ci95"]
        verdict = (
            f"{label(a)} {'>' if lo > 0 else '<'} {label(b)}"
            if row["excludes_zero"]
            else ("no difference claimed (the interval includes 0)")
        )
        lines.append(
            f"  {label(a) + ' - ' + label(b):<34}{row['mean']:>+9.3f}  "
            f"{f'[{lo:+.3f}, {hi:+.3f}]':<20}{verdict}"
        )
    return lines


def format_matrix(suite: str, matrix: dict) -> list[str]:
    """The WTL outcome matrix (paper Table 3): rows Phase I, columns Phase II."""
    labels, counts = matrix["labels"], matrix["counts"]
    width = max(len(label) for label in labels) + 2
    lines = [f"{suite}: WTL outcome matrix, rows = {matrix['rows']}, columns = {matrix['columns']}"]
    lines.append("  " + " " * width + "".join(f"{label:>{width}}" for label in labels))
    for name, row in zip(labels, counts, strict=True):
        lines.append(f"  {name:<{width}}" + "".join(f"{c:>{width}}" for c in row))
    for key, per_group in matrix.items():  # per_family: one line per group, row by row
        if key.startswith("per_"):
            lines.append(f"  {key.replace('_', ' ')}: the rows above, each as " + "/".join(labels))
            for group, rows in per_group.items():
                cells = "".join(f"{'/'.join(map(str, row)):>{width}}" for row in rows)
                lines.append(f"  {group:<{width}}{cells}")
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
