"""Shared fixtures: models are built once per session, because each takes a few tens of ms."""

from __future__ import annotations

import os
import shutil
import tempfile

import numpy as np
import pytest

from biped.gait import GaitParameters
from biped.model import HumanModel
from biped.swing import SwingCache
from biped.trajectory import GaitTrajectory
from biped.walk import Walker

_CACHE: list[str] = []


def pytest_configure(config: pytest.Config) -> None:
    """The commands' swing cache in a folder of the session's own, not the user's."""
    _CACHE.append(tempfile.mkdtemp(prefix="pedlab-swings-"))
    os.environ["PEDLAB_CACHE_DIR"] = _CACHE[0]


def pytest_unconfigure(config: pytest.Config) -> None:
    for folder in _CACHE:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture(scope="session")
def human() -> HumanModel:
    """The default subject, 1.75 m and 70 kg."""
    return HumanModel.for_subject(1.75, 70.0)


@pytest.fixture(scope="session")
def swing_folder() -> str:
    """The session's folder of solved swings (the commands' too): a walker solved once."""
    return _CACHE[0]


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator, new for each test."""
    return np.random.default_rng(20260101)


@pytest.fixture(scope="session")
def swing_cache() -> SwingCache:
    """One cache for the whole session: each distinct swing is solved once."""
    return SwingCache()


@pytest.fixture(scope="session")
def normal_gait() -> GaitParameters:
    """A normal walk for the default subject (1.75 m, 1.3 m/s)."""
    return GaitParameters.normal(height_m=1.75)


@pytest.fixture(scope="session")
def walk(human: HumanModel, normal_gait: GaitParameters, swing_cache: SwingCache) -> GaitTrajectory:
    """Six steps of the normal walk, from standing to standing, at 100 Hz."""
    return Walker(human, normal_gait, cache=swing_cache).walk(6)
