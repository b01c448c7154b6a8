"""Result plots (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pipeline.methods import label, order  # noqa: E402


def learning_curve_plot(curve: dict, final: dict, metric: str, path: Path, title: str) -> Path:
    """Like the paper's Figure 4: meta-test metric vs training steps, shaded 95% intervals."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    for method, points in curve.items():
        if not points:
            continue
        steps = [int(s) for s in points]
        mean = [points[s]["mean"] for s in points]
        lo = [points[s]["ci95"][0] for s in points]
        hi = [points[s]["ci95"][1] for s in points]
        (line,) = ax.plot(steps, mean, marker="o", ms=3, label=label(method))
        ax.fill_between(steps, lo, hi, color=line.get_color(), alpha=0.2)
    if "expert" in final:
        ax.axhline(final["expert"]["mean"], color="k", ls="--", lw=1, label="expert")
    ax.set_xlabel("meta-training steps")
    ax.set_ylabel(f"meta-test {metric.replace('_', ' ')}")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def group_bars_plot(table: dict, group_name: str, path: Path, title: str) -> Path:
    """Like the paper's Figure 6: grouped bars (overall, then per group), 95% error bars."""
    import numpy as np

    # the final policies of each method (pi_I's trial is part of WTL, not a row of its own)
    methods = sorted((m for m in table if m != "wtl_trial"), key=order)
    groups = sorted(table[methods[0]].get(f"per_{group_name}", {}))
    columns = ["overall", *groups]
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(3.0 + 1.3 * len(columns), 3.8), dpi=120)
    for i, method in enumerate(methods):
        rows = [table[method]] + [table[method][f"per_{group_name}"][g] for g in groups]
        mean = np.array([r["mean"] for r in rows])
        err = np.array([[r["mean"] - r["ci95"][0], r["ci95"][1] - r["mean"]] for r in rows]).T
        x = np.arange(len(columns)) + (i - (len(methods) - 1) / 2) * width
        ax.bar(x, mean, width, yerr=err, capsize=2, label=label(method))
    ax.set_xticks(np.arange(len(columns)), [c.replace("_", " ") for c in columns])
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5))  # beside, not over
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def trial_budget_plot(row: dict, path: Path, title: str) -> Path:
    """Like the paper's Figure 9: BC + SAC success against trials per task (log x), 95%
    intervals, with WTL's one-trial success as the line to reach; 0 trials is BC itself."""
    points = [p for p in row["per_budget"] if p["trials"] > 0]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    trials = [p["trials"] for p in points]
    mean = [p["mean"] for p in points]
    err = [[p["mean"] - p["ci95"][0] for p in points], [p["ci95"][1] - p["mean"] for p in points]]
    ax.errorbar(trials, mean, yerr=err, marker="o", ms=4, capsize=3, label=label("bc_sac"))
    wtl = row["wtl_one_trial"]
    ax.axhline(wtl["mean"], color="C3", lw=1.5, label=f"{label('wtl')}, 1 trial")
    ax.axhspan(*wtl["ci95"], color="C3", alpha=0.15)
    start = next((p for p in row["per_budget"] if p["trials"] == 0), None)
    if start is not None:
        ax.axhline(start["mean"], color="C0", ls=":", lw=1, label="BC (0 trials)")
    ax.set_xscale("log")
    ax.set_xlabel("trials (episodes) per task")
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
