"""Headless Chromium (Debian's ``chromium``, which ``.ci/run`` installs) driven by Playwright,
for the viewer's browser test and the docs' screenshots (``benchmarks/viz_screenshots.py``).

Playwright's own browser download is never used (no network): it launches the system binary.
The flags keep Chromium off the network (this machine's is closed) and give WebGL on the CPU
(SwiftShader), which rerun's web viewer draws with when there is no GPU.
"""

from __future__ import annotations

import shutil
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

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


@contextmanager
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


def settled_screenshot(page, url: str, path: Path, timeout_s: float = 180.0) -> np.ndarray:
    """Load ``url``, wait until two screenshots 3 s apart are (nearly) the same, keep the last:
    the viewer has loaded its wasm, the recording and drawn the layout. RGB array."""
    from PIL import Image

    page.goto(url, wait_until="load", timeout=int(timeout_s * 1000))
    deadline, previous = time.monotonic() + timeout_s, None
    while True:
        time.sleep(3.0)
        page.screenshot(path=str(path))
        pixels = np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)
        if previous is not None and changed_fraction(previous, pixels) < 0.002:
            return pixels
        if time.monotonic() > deadline:
            return pixels
        previous = pixels


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    """The fraction of pixels that differ (by more than a little) between two screenshots."""
    return float((np.abs(a - b).max(axis=-1) > 24).mean())


def wait_for_line(process: subprocess.Popen, prefix: str, timeout_s: float = 300.0) -> str:
    """The first line of ``process``'s stdout that starts with ``prefix``."""
    deadline = time.monotonic() + timeout_s
    seen = []
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            if process.poll() is not None:
                raise RuntimeError(f"exited {process.returncode}: {''.join(seen)}")
            continue
        seen.append(line)
        if line.startswith(prefix):
            return line
    raise TimeoutError(f"no line starting {prefix!r} in {timeout_s} s: {''.join(seen)}")
