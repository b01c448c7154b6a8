"""The episode stages under each executor and worker count, on the outputs of a finished run.

For each stage (default: the reacher's demos, trials and meta-test rollouts) and each
(executor, -j) pair, every stage upstream of it is hard-linked from ``--from`` (a finished
``wtl run`` of the same preset) into a fresh output dir, then ``wtl run STAGE`` makes the stage
again there; the wall time is the whole command's (a Ray run includes starting its local
cluster), and the files are compared with those in ``--from`` (all but ``wtl_run.json``).

Run alone on an idle machine:
  uv run python benchmarks/ray_executor.py --from outputs [--stages ...] [--runs ray:1 ray:2]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pipeline.config import load_config  # noqa: E402
from pipeline.lineage import version_dir  # noqa: E402
from pipeline.runner import stage_versions  # noqa: E402


def _files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes()
        for p in sorted(root.rglob("*"))
        if p.is_file() and p.name != "wtl_run.json"
    }


def _link_tree(source: Path, target: Path) -> None:
    for path in source.rglob("*"):
        dest = target / path.relative_to(source)
        if path.is_dir():
            dest.mkdir(parents=True, exist_ok=True)
        else:
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.link(path, dest)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="source", type=Path, required=True)
    parser.add_argument("--preset", default="default")
    parser.add_argument(
        "--stages", nargs="+", default=["reacher_demos", "reacher_trials", "reacher_rollouts"]
    )
    parser.add_argument("--runs", nargs="+", default=["ray:1", "ray:2"], help="EXECUTOR:JOBS")
    args = parser.parse_args()
    config = load_config(ROOT / "stages.yaml", args.preset)
    versions = stage_versions(config)
    print(f"{'stage':<20} {'executor':<8} {'-j':>3} {'wall s':>8}  same files as --from")
    for stage in args.stages:
        made = version_dir(args.source, stage, versions[stage]["version"])
        if not made.is_dir():
            raise SystemExit(f"{made}: not made; run `wtl run {stage} --out {args.source}` first")
        for run in args.runs:
            executor, jobs = run.split(":")
            with tempfile.TemporaryDirectory(dir=args.source.parent) as tmp:
                out = Path(tmp)
                for upstream in config.upstream_closure([stage]):
                    if upstream != stage:
                        version = versions[upstream]["version"]
                        _link_tree(version_dir(args.source, upstream, version),
                                   version_dir(out, upstream, version))  # fmt: skip
                command = [
                    sys.executable, "-m", "pipeline", "run", stage, "--preset", args.preset,
                    "--out", str(out), "--executor", executor, "-j", jobs, "--quiet",
                ]  # fmt: skip
                started = time.perf_counter()
                subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
                wall = time.perf_counter() - started
                same = _files(version_dir(out, stage, versions[stage]["version"])) == _files(made)
                print(f"{stage:<20} {executor:<8} {jobs:>3} {wall:8.1f}  {same}", flush=True)


if __name__ == "__main__":
    main()
