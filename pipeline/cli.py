"""The `wtl` command."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

from pipeline.config import DEFAULT_PRESET, ConfigError, load_config
from pipeline.runner import EXECUTORS, StageCodeChanged
from pipeline.viz_command import add_arguments as viz_arguments
from pipeline.workers import unwind_on_sigterm, usable_cpus

DEFAULT_CONFIG = "stages.yaml"
DEFAULT_OUT = "outputs"


def _pipeline_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("-c", "--config", default=DEFAULT_CONFIG, help="the stages file")
    parser.add_argument("--preset", default=DEFAULT_PRESET, help="params preset (smoke, paper...)")
    parser.add_argument("--out", default=DEFAULT_OUT, type=Path, help="where outputs live")


def _remote_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--remote", help="a git+LFS remote (URL or path); default: the HF hub")
    _pipeline_args(parser)


def cmd_run(args: argparse.Namespace) -> int:
    from pipeline.runner import run

    if args.ray_address and args.executor != "ray":
        raise ConfigError(f"--ray-address {args.ray_address}: it needs --executor ray")
    config = load_config(args.config, args.preset)
    run(
        config,
        args.out,
        args.stages or None,
        force=args.force,
        quiet=args.quiet,
        jobs=args.jobs or (None if args.executor == "ray" else usable_cpus()),
        threads=args.threads,
        executor=args.executor,
        ray_address=args.ray_address,
    )
    from pipeline.results import collect_results, format_table

    results = collect_results(config, args.out)
    if results:
        print("\n" + format_table(results))
    return 0


def cmd_results(args: argparse.Namespace) -> int:
    from pipeline.results import collect_results, format_table

    config = load_config(args.config, args.preset, cached=True)  # reads files, runs nothing
    notes: list[str] = []
    results = collect_results(config, args.out, notes)
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    if not results:
        raise FileNotFoundError(
            f"no results under {args.out} for preset {args.preset!r}; "
            f"run `wtl run --preset {args.preset}` first"
        )
    if args.json:
        print(json.dumps({k: v for k, v in results.items() if k != "curves"}, indent=2))
    else:
        print(format_table(results))
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    from pipeline.runner import status

    config = load_config(args.config, args.preset, cached=True)
    for line in status(config, args.out):
        print(line.line())
    return 0


def cmd_stages(args: argparse.Namespace) -> int:
    config = load_config(args.config, args.preset, cached=True)
    for name, spec in config.stages.items():
        deps = ", ".join(f"{role}={up}" for role, up in spec.deps.items()) or "-"
        print(f"{name:<24} fn={spec.fn:<20} deps: {deps:<40} output: {spec.output}")
        if spec.description:
            print(f"{'':<24} {spec.description}")
    return 0


def cmd_viz(args: argparse.Namespace) -> int:
    from pipeline.viz_command import run_viz

    try:
        return run_viz(args)
    except ValueError as err:  # a bad --episode / --task / dataset kind: say which
        print(f"wtl: error: {err}", file=sys.stderr)
        return 2


def cmd_push(args: argparse.Namespace) -> int:
    from pipeline.remotes import SyncError
    from pipeline.sync import push

    try:
        print(
            push(
                load_config(args.config, args.preset, cached=True),
                args.out,
                args.stage,
                args.repo_id,
                args.remote,
            )
        )
    except SyncError as err:
        print(f"wtl push: error: {err}", file=sys.stderr)
        return 2
    return 0


def cmd_pull(args: argparse.Namespace) -> int:
    from pipeline.remotes import SyncError
    from pipeline.sync import pull

    config = load_config(args.config, args.preset, cached=True)
    try:
        _, report = pull(config, args.out, args.repo_id, args.revision, args.remote)
    except SyncError as err:
        print(f"wtl pull: error: {err}", file=sys.stderr)
        return 2
    print(report)
    return 0


def cmd_gc(args: argparse.Namespace) -> int:
    from pipeline.runner import garbage

    base = load_config(args.config, cached=True)
    configs = [load_config(args.config, preset, cached=True) for preset in base.presets]
    found = garbage(configs, args.out)
    for path in found:
        print(("would remove " if args.dry_run else "removing ") + str(path))
        if not args.dry_run:
            shutil.rmtree(path)
    if not found:
        print("nothing to remove")
    return 0


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text}")
    return value


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wtl")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="wtl", description=__doc__)
    parser.add_argument("--version", action="version", version=f"wtl {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="run stages that are out of date (default: all)")
    p.add_argument("stages", nargs="*", metavar="STAGE")
    _pipeline_args(p)
    p.add_argument("--force", action="store_true", help="re-run the named stages (and deps)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "-j",
        "--jobs",
        type=_positive,
        help="stages run side by side, each in a worker process, and a stage's training "
        "seeds (or trial policy seeds) in up to 2 x JOBS processes (default: the usable CPUs, "
        f"here {usable_cpus()}; under Ray the cluster's CPUs / THREADS); changes nothing made",
    )
    p.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="local",
        help="local: worker processes on this machine; ray: every stage, and every training "
        "seed or trial policy seed of one, a Ray task (docs/distributed.md); changes "
        "nothing made",
    )
    p.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="the Ray cluster to run on (HOST:PORT, or auto); default: a local cluster "
        "started for the run (with --executor ray)",
    )
    p.add_argument(
        "--threads",
        type=_positive,
        default=1,
        help="torch intra-op threads per stage (default 1: robust to a shared machine, and "
        "results do not depend on the machine's core count); recorded in wtl_run.json",
    )
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("status", help="up to date / stale (and why) / missing, per stage")
    _pipeline_args(p)
    p.set_defaults(func=cmd_status)

    p = sub.add_parser("stages", help="the declared stages, their deps and outputs")
    _pipeline_args(p)
    p.set_defaults(func=cmd_stages)

    p = sub.add_parser("results", help="the meta-test results table (or --json) from disk")
    _pipeline_args(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_results)

    sub.add_parser(
        "eval",
        help="evaluate saved policies on meta-test tasks (lerobot-eval style draccus flags: "
        "--policy.path= --env.type= --eval.n_episodes= --output_dir=)",
    )

    p = sub.add_parser(
        "viz",
        help="a dataset or stage in the rerun viewer: an episode, a task's demo/trial/re-trial, "
        "or the outcome matrix (--save FILE.rrd offline, --serve on 127.0.0.1)",
    )
    _pipeline_args(p)
    viz_arguments(p)
    p.set_defaults(func=cmd_viz)

    p = sub.add_parser("push", help="publish a stage's dataset, tagged with its version")
    p.add_argument("stage", metavar="STAGE")
    p.add_argument("--repo-id", required=True, help="ORG/NAME")
    _remote_args(p)
    p.set_defaults(func=cmd_push)

    p = sub.add_parser("pull", help="download a stage dataset by tag, verify it, place it")
    p.add_argument("repo_id", metavar="ORG/NAME")
    p.add_argument("--revision", required=True, help="a stage version tag (or v3.0)")
    _remote_args(p)
    p.set_defaults(func=cmd_pull)

    p = sub.add_parser("gc", help="remove outputs that no declared preset points at")
    _pipeline_args(p)
    p.add_argument("--dry-run", action="store_true")
    p.set_defaults(func=cmd_gc)
    return parser


# the only commands that may reach the network (eval: a hub id as --policy.path)
HUB_COMMANDS = ("push", "pull", "eval")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not (argv and argv[0] in HUB_COMMANDS):
        # loading a local dataset never asks the hub (the user's own setting wins)
        os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")
    unwind_on_sigterm()
    if argv and argv[0] == "eval":  # draccus flags (--policy.path=...), as lerobot-eval takes
        return _run_eval(argv[1:])
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:  # `wtl results --json | head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (ConfigError, FileNotFoundError, StageCodeChanged) as err:
        print(f"wtl: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # --out a file or read-only, a full disk: what and where
        where = f" ({err.filename})" if err.filename else ""
        print(f"wtl: error: {err.strerror or err}{where}", file=sys.stderr)
        return 2


def _run_eval(argv: list[str]) -> int:
    from pipeline.eval_command import EvalInputError
    from pipeline.eval_command import main as eval_main
    from policies.factory import PolicyLoadError

    try:
        return eval_main(argv)
    except (EvalInputError, PolicyLoadError, FileNotFoundError) as err:
        print(f"wtl eval: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
