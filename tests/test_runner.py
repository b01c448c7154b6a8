"""Runner semantics: skip, re-run on change, downstream invalidation, atomicity, bad config."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import toy_stages  # noqa: F401  (registers toy_source, toy_double)

from pipeline.cli import main
from pipeline.config import ConfigError, load_config
from pipeline.lineage import lock_path, read_lineage
from pipeline.runner import run, stage_versions, status

PIPELINE = """
stages:
  source:
    fn: toy_source
    params: {n: 3}
  double:
    fn: toy_double
    deps: {source: source}
  other:
    fn: toy_source
    params: {n: 5}
presets:
  small:
    source: {n: 2}
"""


def write(tmp_path: Path, text: str = PIPELINE) -> Path:
    path = tmp_path / "stages.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def quiet_run(config, out, targets=None, force=False):
    log: list[str] = []
    run(config, out, targets, force=force, quiet=True, log=log.append)
    return [" ".join(line.split()[:2]) for line in log if not line.startswith("[done]")]


def test_runs_in_dependency_order_then_skips(tmp_path):
    config = load_config(write(tmp_path))
    out = tmp_path / "out"
    assert quiet_run(config, out) == ["[run] source", "[run] double", "[run] other"]
    written = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    assert quiet_run(config, out) == ["[skip] source", "[skip] double", "[skip] other"]
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == written  # nothing rewritten
    versions = stage_versions(config)
    doubled = out / "double" / versions["double"]["version"] / "values.txt"
    assert doubled.read_text().split() == ["0.0", "2.0", "4.0"]


def test_param_change_reruns_stage_and_downstream_only(tmp_path):
    out = tmp_path / "out"
    quiet_run(load_config(write(tmp_path)), out)
    changed = load_config(write(tmp_path, PIPELINE.replace("params: {n: 3}", "params: {n: 4}")))
    lines = {s.stage: s for s in status(changed, out)}
    assert lines["source"].state == "stale" and "params changed: n" in lines["source"].reasons
    assert lines["double"].state == "stale"
    assert "upstream source changed" in lines["double"].reasons
    assert lines["other"].state == "up to date"
    assert quiet_run(changed, out) == ["[run] source", "[run] double", "[skip] other"]


def test_named_stage_runs_only_its_closure(tmp_path):
    out = tmp_path / "out"
    assert quiet_run(load_config(write(tmp_path)), out, ["double"]) == [
        "[run] source",
        "[run] double",
    ]
    with pytest.raises(ConfigError, match="no stage named 'nope'"):
        quiet_run(load_config(write(tmp_path)), out, ["nope"])


def test_preset_overrides_params_and_versions_differ(tmp_path):
    base = load_config(write(tmp_path))
    small = load_config(write(tmp_path), "small")
    assert small.stages["source"].params["n"] == 2
    assert base.stages["source"].params["n"] == 3
    v_base, v_small = stage_versions(base), stage_versions(small)
    assert v_base["source"]["version"] != v_small["source"]["version"]
    assert v_base["double"]["version"] != v_small["double"]["version"]
    assert v_base["other"]["version"] == v_small["other"]["version"]
    assert stage_versions(load_config(write(tmp_path)))["source"] == v_base["source"]


def test_lineage_records_params_inputs_code_and_time(tmp_path):
    config = load_config(write(tmp_path))
    out = tmp_path / "out"
    quiet_run(config, out)
    versions = stage_versions(config)
    lineage = read_lineage(out / "double" / versions["double"]["version"])
    assert lineage["stage"] == "double" and lineage["params"] == {"factor": 2}
    assert lineage["inputs"]["source"] == {
        "stage": "source",
        "version": versions["source"]["version"],
    }
    assert lineage["code_version"] and lineage["created_at"] and "duration_s" in lineage


def test_failing_stage_leaves_nothing(tmp_path):
    config = load_config(write(tmp_path, PIPELINE.replace("{n: 3}", "{n: 3, fail: true}")))
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="told to fail"):
        quiet_run(config, out, ["source"])
    # no output and no temp dir: only the version's lock file (locks are never deleted)
    version = status(config, out)[0].version
    assert list((out / "source").iterdir()) == [lock_path(out, "source", version)]
    assert status(config, out)[0].state == "missing"


def test_killed_stage_is_not_taken_for_finished(tmp_path):
    path = write(tmp_path, PIPELINE.replace("{n: 3}", "{n: 3, sleep_s: 30}"))
    out = tmp_path / "out"
    script = textwrap.dedent(f"""
        import sys; sys.path.insert(0, {str(Path(__file__).parent)!r})
        import toy_stages
        from pipeline.config import load_config
        from pipeline.runner import run
        run(load_config({str(path)!r}), {str(out)!r}, ["source"], quiet=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], cwd=tmp_path)
    deadline = time.time() + 120  # the process imports lerobot first: slow beside other tests
    while not list(out.glob("source/.tmp-*/partial.txt")) and time.time() < deadline:
        time.sleep(0.05)
    assert list(out.glob("source/.tmp-*/partial.txt")), "stage never started"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    config = load_config(path)
    assert [s.state for s in status(config, out)][0] == "missing"
    # a later run cleans the abandoned temp dir and materialises the stage properly
    fast = load_config(write(tmp_path))
    quiet_run(fast, out, ["source"])
    assert not list(out.glob("source/.tmp-*"))


def test_force_reruns(tmp_path):
    config = load_config(write(tmp_path))
    out = tmp_path / "out"
    quiet_run(config, out)
    assert quiet_run(config, out, ["double"], force=True) == ["[run] source", "[run] double"]


def stage_module(folder: Path, name: str, inputs: tuple[str, ...] = ()) -> Path:
    """A module defining the stage ``name`` (it writes "one" to v.txt), to edit in a test."""
    module = folder / f"{name}.py"
    module.write_text(
        textwrap.dedent(f"""
        from dataclasses import dataclass
        from pipeline.registry import stage

        @dataclass
        class P:
            n: int = 1

        @stage({name!r}, params=P, output="checkpoint", inputs={inputs!r})
        def {name}(params, ctx):
            (ctx.output / "v.txt").write_text("one")
        """)
    )
    return module


def test_code_change_makes_stage_stale(tmp_path, monkeypatch):
    module = stage_module(tmp_path, "toy_code_stage")
    monkeypatch.syspath_prepend(str(tmp_path))
    import toy_code_stage  # noqa: F401

    path = write(tmp_path, "stages:\n  s:\n    fn: toy_code_stage\n")
    out = tmp_path / "out"
    quiet_run(load_config(path), out)
    module.write_text(module.read_text().replace('"one"', '"two"'))
    (line,) = status(load_config(path), out)
    assert line.state == "stale" and line.reasons == ("code changed",)


def test_default_targets_are_what_a_bare_run_runs(tmp_path):
    config = load_config(write(tmp_path, PIPELINE + "default_targets: [double]\n"))
    out = tmp_path / "out"
    assert quiet_run(config, out) == ["[run] source", "[run] double"]
    assert quiet_run(config, out, ["other"]) == ["[run] other"]


OPTIONAL = """
stages:
  source: {fn: toy_source, params: {n: 3}}
  extra: {fn: toy_source, params: {n: 2, scale: 10.0}}
  total: {fn: toy_sum, deps: {source: source, extra: extra}}
presets:
  without_extra:
    total: {deps: {extra: null}}
  extra_as_source:
    total: {deps: {source: extra}}
"""


def test_a_preset_unbinds_an_optional_input_or_rebinds_one(tmp_path):
    path, out = write(tmp_path, OPTIONAL), tmp_path / "out"

    def total(preset: str) -> float:
        config = load_config(path, preset)
        paths = run(config, out, ["total"], quiet=True, log=lambda *_: None)
        return float((paths["total"] / "values.txt").read_text()), set(paths)

    assert total("default") == (3.0 + 10.0, {"source", "extra", "total"})
    assert total("without_extra") == (3.0, {"source", "total"})  # extra is not even run
    assert total("extra_as_source") == (10.0 + 10.0, {"extra", "total"})


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("stages:\n  a:\n    fn: nope\n", "stages.a.fn: unknown stage function 'nope'"),
        (
            "stages:\n  a:\n    fn: toy_double\n    deps: {source: ghost}\n",
            "stages.a.deps.source: no stage named 'ghost'",
        ),
        (
            "stages:\n  a:\n    fn: toy_double\n    deps: {source: b}\n"
            "  b:\n    fn: toy_double\n    deps: {source: a}\n",
            "dependency cycle",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\n    params: {n: three}\n",
            "stages.a.params.n: expected int, got 'three'",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\n    params: {n: true}\n",
            "stages.a.params.n: expected int",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\n    params: {bogus: 1}\n",
            "stages.a.params.bogus: unknown param",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\npresets:\n  p:\n    a: {bogus: 1}\n",
            "presets.p.a.bogus: unknown param",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\npresets:\n  p:\n    b: {n: 1}\n",
            "presets.p.b: no stage named 'b'",
        ),
        ("stages:\n  a:\n    fn: toy_double\n", "stages.a.deps: stage function 'toy_double' takes"),
        ("stages:\n  a:\n    fn: toy_source\n    colour: red\n", "stages.a: unknown key"),
        ("stages: [1, 2]\n", "'stages' must be a non-empty mapping"),
        (
            "stages:\n  a:\n    fn: toy_source\ndefault_targets: [a, ghost]\n",
            "default_targets: no stage named ghost",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\n  b:\n    fn: toy_sum\n    deps: {source: a}\n"
            "presets:\n  p:\n    b: {deps: {source: null}}\n",
            "presets.p.b.deps.source: a required input cannot be unbound",
        ),
        (
            "stages:\n  a:\n    fn: toy_source\n  b:\n    fn: toy_sum\n    deps: {source: a}\n"
            "presets:\n  p:\n    b: {deps: {colour: a}}\n",
            "presets.p.b.deps.colour: 'toy_sum' has no input 'colour'",
        ),
        ("stages:\n  a: {fn: toy_source\n", "not valid YAML"),
        (
            "stages:\n  a:\n    fn: collect_trials\n    deps: {demos: a, trial_policy: a}\n"
            "    params: {conditioning_demo: second}\n",
            "stages.a.params.conditioning_demo: expected one of 'first', 'any', got 'second'",
        ),
        # a training stage's policy_config is the policy's own config, checked at load
        (
            "stages:\n  a:\n    fn: train_policy\n    deps: {demos: a}\n"
            "    params: {policy: mil, policy_config: {demo_embeding: temporal_conv}}\n",
            "stages.a.params.policy_config.demo_embeding: unknown key of policy 'wtl_mil'",
        ),
        (
            "stages:\n  a:\n    fn: train_policy\n    deps: {demos: a}\n"
            "    params: {policy: mil, policy_config: {head: mdx}}\n",
            "stages.a.params.policy_config.head: expected one of 'mse', 'gaussian', 'mdn'",
        ),
        (
            "stages:\n  a:\n    fn: train_policy\n    deps: {demos: a}\n"
            "    params: {policy: mil}\npresets:\n  p:\n    a: {policy_config: {keypoints: 1.5}}\n",
            "presets.p.a.policy_config.keypoints: expected int",
        ),
        (
            "stages:\n  a:\n    fn: train_retrial\n    deps: {demos: a, trials: a}\n"
            "    params: {policy: mil}\n",
            "stages.a.params.policy: expected one of 'wtl', got 'mil'",
        ),
        (
            "stages:\n  a:\n    fn: train_policy\n    deps: {demos: a}\n    params:\n"
            "      policy: bc\n      policy_config: {trial_embedding: temporal_conv, "
            "trial_conv_demo: steps}\n",
            "stages.a.params.policy_config: BCConfig.trial_conv_demo: 'steps' pairs",
        ),
    ],
)
def test_bad_config_errors_name_file_and_key(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load_config(path)
    assert str(path) in str(err.value) and message in str(err.value)


@pytest.mark.parametrize(
    "text, message",
    [
        ("stages:\n  a:\n    fn: toy_source\n    params: {n: 1.5}\n", "stages.a.params.n"),
        (
            "stages:\n  d:\n    fn: reacher_demos\n  a:\n    fn: train_policy\n"
            "    deps: {demos: d}\n    params: {policy: bc, policy_config: {hiden_dims: [8]}}\n",
            "stages.a.params.policy_config.hiden_dims",
        ),
    ],
)
def test_cli_bad_config_writes_nothing(tmp_path, capsys, text, message):
    path = write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["run", "-c", str(path), "--out", str(out), "--quiet"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_cli_unknown_preset(tmp_path, capsys):
    path = write(tmp_path)
    assert main(["status", "-c", str(path), "--preset", "huge", "--out", str(tmp_path)]) == 2
    assert "unknown preset 'huge'" in capsys.readouterr().err


def test_cli_status_and_stages_and_gc(tmp_path, capsys):
    path = write(tmp_path)
    out = tmp_path / "out"
    assert main(["run", "-c", str(path), "--out", str(out), "--quiet", "source"]) == 0
    capsys.readouterr()
    assert main(["status", "-c", str(path), "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert "up to date" in lines[0] and "missing" in lines[1]
    # an up-to-date output says how long it took to make (its run file's figure)
    made = stage_versions(load_config(path))["source"]["version"]
    took = read_lineage(out / "source" / made)["duration_s"]
    assert lines[0].endswith(f"made in {took:.1f}s") and "made in" not in lines[1]
    assert main(["stages", "-c", str(path)]) == 0
    assert "deps: source=source" in capsys.readouterr().out
    # a version no preset points at any more is garbage; current ones are kept
    old = load_config(path)
    old_version = stage_versions(old)["source"]["version"]
    path.write_text(PIPELINE.replace("{n: 3}", "{n: 7}"))
    assert main(["run", "-c", str(path), "--out", str(out), "--quiet", "source"]) == 0
    assert main(["gc", "-c", str(path), "--out", str(out)]) == 0
    assert not (out / "source" / old_version).exists()
    assert (out / "source" / stage_versions(load_config(path))["source"]["version"]).exists()


def test_stage_modules_know_no_robot():
    """docs/ARCHITECTURE.md's rule: stage modules import no env module; robot facts reach
    them through pipeline.suites (a suite's demos stage imports its suite module)."""
    from conftest import ROOT

    from pipeline.code_version import _imports

    for path in sorted((ROOT / "pipeline" / "stages").glob("*.py")):
        name = f"pipeline.stages.{path.stem}"
        direct = {m for m in _imports(name, path) if m == "env" or m.startswith("env.")}
        assert not direct, (path.name, direct)


SIDE_BY_SIDE = """
stages:
  left:
    fn: toy_source
    params: {n: 3, sleep_s: 3}
  right:
    fn: toy_source
    params: {n: 4, sleep_s: 3}
  both:
    fn: toy_sum
    deps: {source: left, extra: right}
"""


def _content(out: Path) -> dict[str, bytes]:
    """Every file a run made but its run record (times, threads)."""
    return {
        str(f.relative_to(out)): f.read_bytes()
        for f in sorted(out.rglob("*"))
        if f.is_file() and f.name != "wtl_run.json" and not f.name.startswith(".lock")
    }


def _interval(output: Path) -> tuple[float, float]:
    from datetime import datetime

    record = json.loads((output / "wtl_run.json").read_text())
    end = datetime.fromisoformat(record["created_at"]).timestamp()
    return end - record["duration_s"], end


def test_independent_stages_run_side_by_side_and_make_the_same_files(tmp_path, monkeypatch):
    config = load_config(write(tmp_path, SIDE_BY_SIDE))
    quiet = {"quiet": True, "log": lambda *_: None}
    one = run(config, tmp_path / "one", jobs=1, **quiet)
    (tmp_path / "meet").mkdir()
    # each source waits until both have started: the run ends only if they ran side by side
    monkeypatch.setenv("WTL_TOY_MEET", f"{tmp_path / 'meet'}:2")
    two = run(config, tmp_path / "two", jobs=2, **quiet)
    assert len(list((tmp_path / "meet").iterdir())) == 2
    assert _content(tmp_path / "one") == _content(tmp_path / "two")
    (l_start, l_end), (r_start, r_end) = _interval(one["left"]), _interval(one["right"])
    assert max(l_start, r_start) >= min(l_end, r_end)  # one after the other
    assert (two["both"] / "values.txt").read_text() == "9.0"  # 0+1+2 and 0+1+2+3


def test_a_stage_in_a_worker_may_start_processes_of_its_own(tmp_path):
    text = SIDE_BY_SIDE.replace("{n: 3, sleep_s: 3}", "{n: 3, pool: true}")
    paths = run(load_config(write(tmp_path, text)), tmp_path / "out", jobs=2, quiet=True)
    assert (paths["both"] / "values.txt").read_text() == "9.0"


def test_a_stage_failing_in_a_worker_is_raised_and_nothing_downstream_runs(tmp_path):
    from pipeline.lineage import is_complete

    text = SIDE_BY_SIDE.replace("{n: 3, sleep_s: 3}", "{n: 3, fail: true}")
    config, out = load_config(write(tmp_path, text)), tmp_path / "out"
    with pytest.raises(RuntimeError, match="toy_source was told to fail"):
        run(config, out, jobs=2, quiet=True, log=lambda *_: None)
    versions = stage_versions(config)
    assert (out / "right" / versions["right"]["version"]).is_dir()  # it was running: it ends
    assert not is_complete(out / "left" / versions["left"]["version"])
    assert not list((out / "left").glob(".tmp-*"))  # the failing stage cleaned up
    assert not (out / "both").exists()


def test_a_killed_worker_is_an_error_naming_its_stage(tmp_path):
    from pipeline.lineage import abandoned_temp_dirs, is_complete
    from pipeline.workers import WorkerDied

    text = SIDE_BY_SIDE.replace("{n: 3, sleep_s: 3}", "{n: 3, killed: true}")
    config, out = load_config(write(tmp_path, text)), tmp_path / "out"
    with pytest.raises(WorkerDied, match=r"running left died \(exit code -9\)"):
        run(config, out, jobs=2, quiet=True, log=lambda *_: None)
    left = out / "left" / stage_versions(config)["left"]["version"]
    assert not is_complete(left) and not (out / "both").exists()
    # what the dead worker was writing is swept by the next run (its lock died with it)
    assert [p.parent.name for p in abandoned_temp_dirs(out)] == ["left"]


def test_map_jobs_gives_results_in_order_with_progress_and_raises_a_failure():
    from toy_stages import doubled

    from pipeline.workers import map_jobs

    heard = []
    results = map_jobs(doubled, [(1,), (2,), (3,)], 2, lambda n, **p: heard.append((n, p)))
    assert results == [2, 4, 6]
    assert sorted(p["last"] for _, p in heard) == [1, 2, 3] and sum(n for n, _ in heard) == 3
    assert map_jobs(doubled, [(5,)], 1) == [10]  # in this process
    with pytest.raises(ValueError, match="doubled: -1 is negative"):
        map_jobs(doubled, [(1,), (-1,), (3,)], 2)


def test_map_jobs_runs_three_jobs_at_once_on_two_processes(tmp_path):
    """Up to twice ``processes``: 3 seeds on 2 cores share them and end together."""
    from toy_stages import meets

    from pipeline.workers import map_jobs

    assert map_jobs(meets, [(str(tmp_path), 3)] * 3, 2) == [True, True, True]


def test_balanced_workers_leave_no_core_idle_in_the_last_round():
    """(jobs, cores) -> workers: the fewest rounds of at most twice the cores, evenly filled.
    5 seeds on 2 cores in 4 workers would leave the fifth alone for a round."""
    from pipeline.workers import balanced_workers

    cases = {(3, 2): 3, (4, 2): 4, (5, 2): 3, (6, 2): 3, (7, 2): 4, (8, 2): 4, (10, 2): 4}
    assert {case: balanced_workers(*case) for case in cases} == cases
    assert balanced_workers(5, 4) == 5 and balanced_workers(2, 1) == 2
    for jobs in range(2, 13):  # up to 3 rounds on 2 cores: the last keeps both busy
        workers = balanced_workers(jobs, 2)
        last = jobs - (-(-jobs // workers) - 1) * workers
        assert workers <= 4 and last >= 2, (jobs, workers)


def test_jobs_and_threads_must_be_positive(tmp_path, capsys):
    path = write(tmp_path)
    for flag in ("--jobs", "--threads"):
        with pytest.raises(SystemExit) as exit_info:
            main(["run", "-c", str(path), "--out", str(tmp_path / "out"), flag, "0"])
        assert exit_info.value.code == 2
        assert "expected an integer >= 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_status_from_the_cache_imports_nothing_heavy_and_says_the_same(tmp_path, user_env):
    """`wtl status` after any validation of the same file and code: no torch, no lerobot, no
    stage module imported, and the same versions as a full validation."""
    from conftest import ROOT

    cache, out = tmp_path / "cache", tmp_path / "out"
    env = {**user_env, "WTL_CACHE_DIR": str(cache)}
    probe = (
        "import sys; from pipeline.cli import main; main(sys.argv[1:]); "
        "heavy = sorted(m for m in ('torch', 'lerobot', 'pipeline.stages.train_policy') "
        "if m in sys.modules); print('heavy:', heavy)"
    )
    args = ["status", "-c", str(ROOT / "stages.yaml"), "--preset", "smoke", "--out", str(out)]

    def status_lines() -> list[str]:
        done = subprocess.run(
            [sys.executable, "-c", probe, *args], env=env, capture_output=True, text=True
        )
        assert done.returncode == 0, done.stderr
        return done.stdout.splitlines()

    first = status_lines()  # validates (imports everything), fills the cache
    assert list(cache.glob("config-*.json"))
    second = status_lines()
    assert second[-1] == "heavy: []"
    assert first[:-1] == second[:-1]
    fresh = load_config(ROOT / "stages.yaml", "smoke")
    assert [line.line() for line in status(fresh, out)] == second[:-1]
    # `wtl results` reads the same cache: no results here, said without importing torch
    args[0] = "results"
    done = subprocess.run(
        [sys.executable, "-c", probe.replace("main(sys.argv[1:])", "print(main(sys.argv[1:]))"),
         *args], env=env, capture_output=True, text=True,
    )  # fmt: skip
    assert "no results under" in done.stdout + done.stderr, done.stderr
    assert done.stdout.splitlines()[-1] == "heavy: []", done.stdout


def test_a_pipeline_imports_only_the_stage_modules_it_declares(tmp_path):
    """Validating and running a file imports the modules of its own stages' functions (found
    in their source), not every stage module with its torch and lerobot; an unknown function
    still lists every registered one."""
    path = write(
        tmp_path, PIPELINE.replace("presets:", "  demos:\n    fn: reacher_demos\npresets:")
    )
    (tmp_path / "toy").mkdir()
    probe = textwrap.dedent(f"""
        import sys; sys.path.insert(0, {str(Path(__file__).parent)!r})
        import toy_stages
        from pipeline.config import load_config
        from pipeline.runner import run
        config = load_config({str(write(tmp_path / "toy", PIPELINE))!r})
        run(config, {str(tmp_path / "out")!r}, quiet=True, log=lambda *_: None)
        ours = lambda: sorted(m for m in sys.modules if m.startswith("pipeline.stages."))
        print(ours(), "torch" in sys.modules)
        load_config({str(path)!r})
        print(ours())
    """)  # fmt: skip
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    toy_only, with_demos = done.stdout.splitlines()
    assert toy_only == "[] False"
    assert with_demos == "['pipeline.stages.reacher_demos']"
    with pytest.raises(ConfigError, match="registered: .*'train_policy'"):
        load_config(write(tmp_path, "stages:\n  a:\n    fn: nope\n"))


def test_the_config_cache_follows_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv("WTL_CACHE_DIR", str(tmp_path / "cache"))
    path = write(tmp_path)
    assert load_config(path, cached=True).stages["source"].params["n"] == 3
    assert load_config(path, "small", cached=True).stages["source"].params["n"] == 2
    path.write_text(path.read_text().replace("params: {n: 3}", "params: {n: 7}"))
    assert load_config(path, cached=True).stages["source"].params["n"] == 7
    path.write_text(path.read_text().replace("params: {n: 7}", "params: {n: 'seven'}"))
    with pytest.raises(ConfigError, match=r"stages\.source\.params\.n"):
        load_config(path, cached=True)  # an invalid file is never a cache hit


CHAINS = """
stages:
  short:
    fn: toy_source
  long_a:
    fn: toy_source
  long_b:
    fn: toy_double
    deps: {source: long_a}
  long_c:
    fn: toy_double
    deps: {source: long_b}
"""


def test_the_longest_path_of_waiting_stages_starts_first(tmp_path):
    from pipeline.runner import _priorities

    config, out = load_config(write(tmp_path, CHAINS)), tmp_path / "out"
    names = list(config.stages)
    first = max(names, key=lambda n: _priorities(config, names, out)[n])
    assert first == "long_a"  # nothing ran yet: the longest chain (3 stages) first
    # with history, each stage weighs what its last run took: a slow `short` goes first
    run(config, out, quiet=True, log=lambda *_: None)
    versions = stage_versions(config)
    for name, took in {"short": 3600, "long_a": 60, "long_b": 60, "long_c": 60}.items():
        record = out / name / versions[name]["version"] / "wtl_run.json"
        record.write_text(json.dumps({**json.loads(record.read_text()), "duration_s": took}))
    priority = _priorities(config, names, out)
    # a path weighs what waits below it: 3600 > 180 > 120 > 60
    assert sorted(names, key=priority.get, reverse=True) == ["short", "long_a", "long_b", "long_c"]


def test_expected_seconds_order_a_fresh_out_and_measured_ones_replace_them(tmp_path):
    from pipeline.runner import _priorities

    text = CHAINS.replace(
        "  short:\n    fn: toy_source\n", "  short:\n    fn: toy_source\n    expected_s: 3600\n"
    )
    config, out = load_config(write(tmp_path, text)), tmp_path / "out"
    names = list(config.stages)
    assert config.stages["short"].expected_s == 3600.0
    # no run in out yet: the declared hour outweighs the chain of three unknown stages
    assert max(names, key=lambda n: _priorities(config, names, out)[n]) == "short"
    # and it is in no version
    (tmp_path / "plain").mkdir()
    plain = stage_versions(load_config(write(tmp_path / "plain", CHAINS)))
    assert stage_versions(config)["short"]["version"] == plain["short"]["version"]
    run(config, out, quiet=True, log=lambda *_: None)
    record = out / "short" / stage_versions(config)["short"]["version"] / "wtl_run.json"
    record.write_text(json.dumps({**json.loads(record.read_text()), "duration_s": 0.001}))
    for name in ("long_a", "long_b", "long_c"):
        done = out / name / stage_versions(config)[name]["version"] / "wtl_run.json"
        done.write_text(json.dumps({**json.loads(done.read_text()), "duration_s": 1.0}))
    assert max(names, key=lambda n: _priorities(config, names, out)[n]) == "long_a"


@pytest.mark.parametrize("bad", ["-1", "soon", "true"])
def test_a_bad_expected_seconds_names_the_stage(tmp_path, bad):
    text = CHAINS.replace(
        "  short:\n    fn: toy_source\n", f"  short:\n    fn: toy_source\n    expected_s: {bad}\n"
    )
    with pytest.raises(ConfigError, match=r"stages\.short\.expected_s"):
        load_config(write(tmp_path, text))


def test_stage_code_edited_during_a_run_is_refused_in_a_worker(tmp_path):
    """A worker imports a stage's module when the stage's turn comes: an edit made after the
    run computed the versions is refused, not run under the old version."""
    module = stage_module(tmp_path, "toy_edited_stage", inputs=("source",))
    path = write(
        tmp_path,
        "stages:\n  slow:\n    fn: toy_source\n    params: {sleep_s: 4}\n"
        "  edited:\n    fn: toy_edited_stage\n    deps: {source: slow}\n",
    )
    script = (
        f"import sys; sys.path[:0] = [{str(Path(__file__).parent)!r}, {str(tmp_path)!r}]\n"
        "import toy_stages, toy_edited_stage\n"
        "from pipeline.cli import main; sys.exit(main(sys.argv[1:]))\n"
    )
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-c", script, "run", "-j", "2", "-c", str(path), "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    for line in proc.stdout:
        if line.startswith("[run]  slow"):
            module.write_text(module.read_text().replace('"one"', '"two"'))
            break
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 2, (stdout, stderr)
    assert "edited: its code changed on disk after this run computed its version" in stderr
    assert not (out / "edited").exists() or not list((out / "edited").glob("[0-9a-f]*"))
