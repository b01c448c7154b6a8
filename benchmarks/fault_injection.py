"""Inject faults into real runs and count what was lost: the figures of docs/reliability.md.

- ``kills``: `wtl run --preset smoke reacher_eval` killed with SIGKILL at a random moment, N
  times, each time resumed; after every kill every finished output must be whole (its files
  are exactly its lineage's manifest), and the resumed outputs must be byte-identical to an
  uninterrupted run's (a run's times live in ``wtl_run.json``, outside the manifest).
- ``force``: a forced re-run of a 400-file output killed at a random moment, N times: the
  output is always the old one or the new one, never a mix.
- ``concurrent``: two `wtl run` on one `--out`, N times: each stage computed once.

Run:  uv run python benchmarks/fault_injection.py --kills 20 --force 20 --concurrent 5
"""

from __future__ import annotations

import argparse
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import toy_stages  # noqa: E402  (registers the toy stages)

from pipeline.config import load_config  # noqa: E402
from pipeline.lineage import content_manifest, is_complete, read_lineage  # noqa: E402
from pipeline.runner import run, stage_versions  # noqa: E402

TOY = toy_stages.FAULT_PIPELINE


def wtl(*args: str, toy: bool = False) -> subprocess.Popen:
    script = "import sys\n"
    if toy:
        script += f"sys.path.insert(0, {str(ROOT / 'tests')!r}); import toy_stages\n"
    script += "from pipeline.cli import main; sys.exit(main(sys.argv[1:]))\n"
    return subprocess.Popen(
        [sys.executable, "-c", script, *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def whole_outputs(out: Path) -> tuple[int, int]:
    """(finished outputs, of which not whole) below ``out``."""
    finished = broken = 0
    for stage in out.iterdir() if out.is_dir() else []:
        for version in stage.iterdir() if stage.is_dir() else []:
            if is_complete(version):
                finished += 1
                broken += content_manifest(version) != read_lineage(version)["manifest"]
    return finished, broken


def manifests(out: Path) -> dict[str, dict]:
    """Per finished output, its files' hashes (every file but the lineage, run and card)."""
    return {
        f"{v.parent.name}/{v.name}": content_manifest(v)
        for v in sorted(out.glob("*/*"))
        if is_complete(v)
    }


def kills(n: int, rng: random.Random, tmp: Path) -> dict:
    reference = tmp / "reference"
    config = load_config(ROOT / "stages.yaml", "smoke")
    run(config, reference, ["reacher_eval"], quiet=True, log=lambda *_: None)
    out, broken_seen, kills_done = tmp / "killed", 0, 0
    for _ in range(n):
        proc = wtl("run", "reacher_eval", "--preset", "smoke", "--out", str(out), "--quiet")
        time.sleep(rng.uniform(1.0, 25.0))
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills_done += 1
        proc.wait()
        broken_seen += whole_outputs(out)[1]
    run(config, out, ["reacher_eval"], quiet=True, log=lambda *_: None)
    same = manifests(out) == manifests(reference)
    return {
        "kills": kills_done,
        "not whole after a kill": broken_seen,
        "resumed identical": same,
    }


def force(n: int, rng: random.Random, tmp: Path) -> dict:
    path = tmp / "toy.yaml"
    path.write_text(TOY)
    config, out = load_config(path), tmp / "force"
    final = out / "files" / stage_versions(config)["files"]["version"]
    run(config, out, ["files"], quiet=True, log=lambda *_: None)
    mixed = missing = kills_done = 0
    for _ in range(n):
        proc = wtl(
            "run", "files", "--force", "--quiet", "-c", str(path), "--out", str(out), toy=True
        )
        time.sleep(rng.uniform(0.5, 3.0))
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            kills_done += 1
        proc.wait()
        if not final.exists():
            missing += 1
        elif content_manifest(final) != read_lineage(final)["manifest"]:
            mixed += 1
        run(config, out, ["files"], quiet=True, log=lambda *_: None)
    return {"kills": kills_done, "a mix of two runs": mixed, "between old and new": missing}


def concurrent(n: int, tmp: Path) -> dict:
    path = tmp / "toy.yaml"
    path.write_text(TOY)
    twice = 0
    for i in range(n):
        out = tmp / f"concurrent{i}"
        procs = [wtl("run", "after", "--quiet", "-c", str(path), "--out", str(out), toy=True)]
        time.sleep(0.3)
        procs.append(wtl("run", "after", "--quiet", "-c", str(path), "--out", str(out), toy=True))
        logs = [p.communicate()[0] for p in procs]
        ran = [
            line.split()[1] for log in logs for line in log.splitlines() if line.startswith("[run]")
        ]
        twice += len(ran) - len(set(ran))
    return {"pairs of runs": n, "stages computed twice": twice}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--force", type=int, default=20)
    parser.add_argument("--concurrent", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    with tempfile.TemporaryDirectory(prefix="wtl-faults-") as tmp:
        tmp = Path(tmp)
        print("kill -9 during a pipeline run:", kills(args.kills, rng, tmp), flush=True)
        print("kill -9 during --force replacement:", force(args.force, rng, tmp), flush=True)
        print("two runs on one --out:", concurrent(args.concurrent, tmp), flush=True)


if __name__ == "__main__":
    main()
