"""Headless Chromium (Debian's ``chromium``, which ``.ci/run`` installs) driven by Playwright,
for the viewer's browser test and the docs' screenshots (``benchmarks/viz_screenshots.py``).

Playwright's own browser download is never used (no network): it launches the system binary.
The flags keep Chromium off the network (this machine's is closed) and give WebGL on the CPU
(SwiftShader), which rerun's web viewer draws with when there is no GPU.
"""

from __future__ import annotations

import contextlib
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

FLAGS = [
    "--no-sandbox",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
]


def chromium_path() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@contextlib.contextmanager
def browser_page(width: int = 1600, height: int = 900):
    """A page of a fresh headless Chromium."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=chromium_path(), headless=True, args=FLAGS
        )
        try:
            yield browser.new_page(viewport={"width": width, "height": height})
        finally:
            browser.close()


def settled_screenshot(
    page, url: str, path: Path, timeout_s: float = 240.0, at_least_s: float = 20.0
) -> np.ndarray:
    """Load ``url``, then keep the screenshot that three shots 4 s apart agree on, taken no
    sooner than ``at_least_s`` after the load (the viewer's wasm, then the recording, arrive
    in steps, and the page may sit still between them). RGB array."""
    from PIL import Image

    deadline = time.monotonic() + timeout_s
    while True:  # the server may still be starting when its link is printed
        try:
            page.goto(url, wait_until="load", timeout=int(timeout_s * 1000))
            break
        except Exception as error:  # playwright's Error; refused until the port listens
            if "ERR_CONNECTION_REFUSED" not in str(error) or time.monotonic() > deadline:
                raise
            time.sleep(1.0)
    earliest, shots = time.monotonic() + at_least_s, []
    while True:
        time.sleep(4.0)
        page.screenshot(path=str(path), timeout=timeout_s * 1000)
        shots = [*shots[-2:], np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)]
        still = len(shots) == 3 and all(changed_fraction(shots[0], s) < 0.002 for s in shots[1:])
        if (still and time.monotonic() > earliest) or time.monotonic() > deadline:
            return shots[-1]


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels that differ (by more than a little) between two screenshots."""
    return float((np.abs(a - b).max(axis=-1) > 24).mean())


def wait_for_line(process: subprocess.Popen, prefix: str, timeout_s: float = 300.0) -> str:
    """The first line of ``process``'s stdout that starts with ``prefix``, within
    ``timeout_s`` even when the process prints nothing. A thread reads the pipe to its end, so
    what the process (and its children) print later never fills it and blocks them."""
    lines: queue.Queue[str] = queue.Queue()

    def pump() -> None:
        for line in process.stdout:
            lines.put(line)
        lines.put("")  # the end of the output

    threading.Thread(target=pump, daemon=True).start()
    deadline, seen = time.monotonic() + timeout_s, []
    while (left := deadline - time.monotonic()) > 0:
        try:
            line = lines.get(timeout=left)
        except queue.Empty:
            break
        if not line:
            process.wait(timeout=30)
            raise RuntimeError(f"exited {process.returncode}: {''.join(seen)}")
        seen.append(line)
        if line.startswith(prefix):
            return line
    raise TimeoutError(f"no line starting {prefix!r} in {timeout_s} s: {''.join(seen)}")


class Served(NamedTuple):
    process: subprocess.Popen
    link: str  # what `wtl viz --serve` printed
    web_port: int
    grpc_port: int


@contextlib.contextmanager
def served(viz_args: list[str], env: dict | None = None):
    """``wtl viz VIZ_ARGS --serve`` on two free loopback ports, as a user starts it, until
    the block ends: then a TERM, by PID, as a user's ``kill`` sends."""
    from conftest import ROOT, free_port

    web, grpc = free_port(), free_port()
    process = subprocess.Popen(
        [Path(sys.executable).parent / "wtl", "viz", *viz_args, "--serve"]
        + ["--web-port", str(web), "--grpc-port", str(grpc)],
        cwd=ROOT,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        yield Served(process, wait_for_line(process, "serving ").split()[1], web, grpc)
    finally:
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=60)


class BrowserDidNotStart(RuntimeError):
    pass


def screenshots_in_a_process(
    pairs: list[tuple[str, Path]], env: dict, start_s: float = 120, timeout_s: float = 420
) -> None:
    """``settled_screenshot`` of each (url, png) in a fresh Python process of its own.
    Raises ``BrowserDidNotStart`` when Chromium has not started within ``start_s`` (seen in
    the full suite: Playwright's driver spinning without ever starting it, where the same test
    alone passes), so a caller can skip rather than hang."""
    started = Path(pairs[0][1]).with_name("browser-started")
    args = [str(a) for pair in pairs for a in pair]
    # a session of its own: Playwright's driver and Chromium are its children, and a kill of
    # the group leaves none of them behind (holding the suite's output, or its CPUs)
    process = subprocess.Popen(
        [sys.executable, __file__, str(started), *args],
        env=env,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + start_s
        while not started.exists() and process.poll() is None:
            if time.monotonic() > deadline:
                raise BrowserDidNotStart(f"Chromium did not start within {start_s:.0f} s")
            time.sleep(1.0)
        if process.wait(timeout=timeout_s) != 0:
            raise RuntimeError(f"the browser process exited {process.returncode}")
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
        process.wait()


if __name__ == "__main__":
    # python tests/browser.py STARTED_MARKER URL PNG [URL PNG ...]
    marker, items = Path(sys.argv[1]), sys.argv[2:]
    with browser_page() as page:
        marker.touch()
        for url, png in zip(items[::2], items[1::2], strict=True):
            settled_screenshot(page, url, Path(png))
