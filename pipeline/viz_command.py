"""`wtl viz`: a dataset (or a stage's current output) in the rerun viewer.

Without --save or --serve it spawns the native viewer as rerun does. --save writes an .rrd
offline (no viewer, no network). --serve writes the recording to an .rrd and serves it with
the rerun CLI's web viewer bound to 127.0.0.1 only (`rerun --serve-web --bind 127.0.0.1`; the
Python serve helpers bind 0.0.0.0), and prints the link that opens the recording (the bare
viewer address opens rerun's welcome screen). A TERM or an interrupt stops the server's whole
process group and removes the temporary recording.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

LOOPBACK = "127.0.0.1"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", help="a dataset directory, or a stage name (its current output)")
    what = parser.add_mutually_exclusive_group()
    what.add_argument("--episode", type=int, help="one episode (any dataset)")
    what.add_argument("--task", type=int, help="demo, trial and re-trial of a meta-test task")
    what.add_argument(
        "--matrix", action="store_true", help="the outcome matrix (default for evaluations)"
    )
    parser.add_argument(
        "--seed", type=int, help="with --task: the policy seed (default: the first)"
    )
    parser.add_argument("--save", type=Path, help="write FILE.rrd, no viewer")
    parser.add_argument("--serve", action="store_true", help="serve the web viewer on 127.0.0.1")
    parser.add_argument("--web-port", type=int, default=9090, help="with --serve: HTTP port")
    parser.add_argument("--grpc-port", type=int, default=9876, help="with --serve: gRPC port")


def resolve_target(target: str, args: argparse.Namespace) -> Path:
    """A dataset directory, or a stage's current output; a scoring stage's output (results,
    no dataset) stands for the rollouts dataset it scored."""
    path = Path(target)
    if not path.is_dir():
        from pipeline.config import load_config
        from pipeline.runner import output_path

        config = load_config(args.config, args.preset, cached=True)  # only its versions
        if target not in config.stages:
            raise FileNotFoundError(
                f"wtl viz: {target!r} is neither a directory nor a stage of {args.config} "
                f"(stages: {', '.join(config.stages)})"
            )
        path = output_path(config, args.out, target)
    return scored_dataset(path)


def scored_dataset(path: Path) -> Path:
    """``path`` if it is a dataset, else the rollouts dataset its lineage names as input."""
    from pipeline.lineage import read_lineage

    if (path / "meta" / "info.json").is_file():
        return path
    rollouts = ((read_lineage(path) or {}).get("inputs") or {}).get("rollouts")
    if rollouts is None:
        return path  # DatasetView.open says what is wrong with it
    return path.parent.parent / rollouts["stage"] / rollouts["version"]


def build_recording(view, args: argparse.Namespace, rec) -> str:
    """Log what the arguments ask for into ``rec``; return a short description."""
    from pipeline.viz import episode_recording, is_evaluation, matrix_recording, task_recording

    if args.task is not None:
        task_recording(view, args.task, rec, seed=args.seed)
        return f"task {args.task}: demo, trial, re-trial"
    if args.matrix or (args.episode is None and is_evaluation(view)):
        counts = matrix_recording(view, rec)
        return f"outcome matrix of {int(counts.sum())} trial / re-trial pairs"
    episode = args.episode or 0
    episode_recording(view, episode, rec)
    return f"episode {episode}"


def run_viz(args: argparse.Namespace) -> int:
    import rerun as rr

    from pipeline.viz import DatasetView

    root = resolve_target(args.target, args)
    view = DatasetView.open(root)
    rec = rr.RecordingStream(
        f"wtl/{root.parent.name}", recording_id=f"{root.parent.name}-{root.name}"
    )
    rrd, scratch = args.save, None
    with _exit_on_terminate():
        if args.serve and rrd is None:
            scratch = Path(tempfile.mkdtemp(prefix="wtl-viz-"))  # removed however we exit
            rrd = scratch / "recording.rrd"
        try:
            return _record_and_show(view, args, rec, rrd)
        finally:
            if scratch is not None:
                shutil.rmtree(scratch, ignore_errors=True)


@contextlib.contextmanager
def _exit_on_terminate():
    """A TERM (a timeout, ``kill``) unwinds like Ctrl-C does, so every ``finally`` runs."""
    previous = signal.signal(signal.SIGTERM, lambda *_: sys.exit(128 + signal.SIGTERM))
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _record_and_show(view, args: argparse.Namespace, rec, rrd: Path | None) -> int:
    if rrd is None:
        rec.spawn()
        build_recording(view, args, rec)
        rec.flush()
        return 0
    # written next to the target and renamed into place: a failed run leaves no .rrd
    rrd.parent.mkdir(parents=True, exist_ok=True)
    partial = rrd.with_name(f".{rrd.name}.partial-{os.getpid()}")
    rec.save(partial)
    try:
        what = build_recording(view, args, rec)
        rec.flush()
        rec.disconnect()
        partial.replace(rrd)
    finally:
        partial.unlink(missing_ok=True)
    print(f"wrote {rrd} ({what})")
    if args.serve:
        return serve(rrd, args.web_port, args.grpc_port)
    return 0


def viewer_link(web_port: int, grpc_port: int) -> str:
    """The web viewer's address with the recording to open (rerun's ``?url=`` parameter)."""
    return f"http://{LOOPBACK}:{web_port}/?url=rerun+http://{LOOPBACK}:{grpc_port}/proxy"


def rerun_binary() -> Path:
    """The rerun CLI's native binary. Its ``rerun`` script is a Python wrapper that runs the
    binary as a child, so stopping the wrapper alone would leave the server listening."""
    import rerun_cli

    return Path(rerun_cli.__file__).parent / "rerun"


def serve(rrd: Path, web_port: int, grpc_port: int) -> int:
    """The rerun CLI's web viewer for ``rrd``, on loopback only, until interrupted."""
    command = [
        str(rerun_binary()),
        "--serve-web",
        "--bind",
        LOOPBACK,
        "--web-viewer-port",
        str(web_port),
        "--port",
        str(grpc_port),
        str(rrd),
    ]
    # its own process group: an interrupt reaches it only through us, and we stop it whole
    process = subprocess.Popen(
        command, env={**os.environ, "RERUN_DISABLE_TELEMETRY": "1"}, start_new_session=True
    )
    print(f"serving {viewer_link(web_port, grpc_port)} (Ctrl-C to stop)", flush=True)
    try:
        return process.wait()
    except KeyboardInterrupt:
        return 130
    finally:
        _stop_group(process)


def _stop_group(process: subprocess.Popen, grace_s: float = 10.0) -> None:
    if process.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()
