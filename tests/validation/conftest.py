"""Fixtures for validation tests: headless Chromium screenshots.

Without Chromium the tests that need it skip, saying why.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from biped.swing import SwingCache
from validation.run.scenario import scenario
from validation.run.simulation import EncounterRecord, run_encounter

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]


def chromium_or_skip() -> str:
    """The Chromium executable, or skip the test with a visible reason."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip(
        "headless Chromium is not installed (Debian package 'chromium'); .ci/run installs it"
    )


def take_screenshot(
    page: Path, png: Path, *, size: tuple[int, int] = (800, 600), virtual_time_ms: int = 8000
) -> np.ndarray:
    """Load ``page`` from disk in headless Chromium and return its screenshot as RGB pixels.

    Headless Chromium now and then writes the screenshot and does not exit (or, on a loaded
    machine, takes minutes to start): a screenshot written is taken, and a hung browser is
    tried once more with a fresh profile before the test fails.
    """
    browser = chromium_or_skip()
    for attempt in range(2):
        profile = png.parent / f".{png.stem}-profile-{attempt}"
        png.unlink(missing_ok=True)
        try:
            subprocess.run(
                [
                    browser,
                    *CHROMIUM_FLAGS,
                    f"--user-data-dir={profile}",
                    f"--window-size={size[0]},{size[1]}",
                    f"--virtual-time-budget={virtual_time_ms}",
                    f"--screenshot={png}",
                    page.resolve().as_uri(),
                ],
                check=True,
                capture_output=True,
                timeout=150,
            )
            break
        except subprocess.TimeoutExpired:
            if png.is_file() and png.stat().st_size > 0:
                break
            if attempt == 1:
                raise
    with Image.open(png) as image:
        return np.asarray(image.convert("RGB"), dtype=int)


@pytest.fixture
def screenshot() -> Callable[..., np.ndarray]:
    """``screenshot(page, png)``: the page rendered by headless Chromium, as RGB pixels."""
    chromium_or_skip()
    return take_screenshot


@pytest.fixture(scope="session")
def encounter(swing_cache: SwingCache) -> EncounterRecord:
    """The seed's experiment in closed loop with voluntary guidance, seed 0."""
    return run_encounter(scenario("head-on"), "guidance", seed=0, cache=swing_cache)


@pytest.fixture(scope="session")
def office_encounter(swing_cache: SwingCache) -> EncounterRecord:
    """The seed's experiment in the office with two more walkers, cut to 5 s (seed 1)."""
    office = scenario("head-on", scene="office", walkers=3, timeout_s=5.0)
    return run_encounter(office, "guidance", seed=1, cache=swing_cache)
