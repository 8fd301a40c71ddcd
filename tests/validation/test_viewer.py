"""The meshcat page: self-contained, and it shows the figure when a browser opens it offline."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from biped.model import HumanModel
from biped.trajectory import GaitTrajectory
from validation.run.simulation import EncounterRecord
from validation.viewer import (
    FURNITURE_RGB,
    WALKER_RGB,
    write_encounter_page,
    write_gait_page,
    write_human_page,
    write_scene_page,
)
from world import Scene


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> Path:
    human = HumanModel.for_subject(1.75, 70.0)
    return write_human_page(human, tmp_path_factory.mktemp("view") / "human.html")


def test_page_needs_no_network(page: Path) -> None:
    text = page.read_text(encoding="utf-8")
    assert "<script" in text
    assert not re.search(r"""src\s*=\s*["']https?://""", text)


def test_page_is_written_without_leftover_temporary_files(page: Path) -> None:
    assert sorted(p.name for p in page.parent.iterdir()) == ["human.html"]


@pytest.mark.browser
def test_screenshot_shows_the_green_left_and_red_right_legs(
    page: Path, tmp_path: Path, screenshot: Callable[..., np.ndarray]
) -> None:
    pixels = screenshot(page, tmp_path / "human.png")
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    # The sky and floor are blue-grey; the legs are the only strongly green or red surfaces.
    greenish = (green > red + 40) & (green > blue + 20)
    reddish = (red > green + 60) & (red > blue + 60)
    assert greenish.sum() > 500
    assert reddish.sum() > 500
    # The figure stands in the middle of the picture, not cut off at its edges.
    columns = np.nonzero(greenish.any(axis=0) | reddish.any(axis=0))[0]
    assert 0.2 * pixels.shape[1] < columns.mean() < 0.8 * pixels.shape[1]


@pytest.fixture(scope="module")
def gait_page(walk: GaitTrajectory, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_gait_page(walk, tmp_path_factory.mktemp("gait") / "walk.html")


def test_gait_page_is_offline(gait_page: Path) -> None:
    text = gait_page.read_text(encoding="utf-8")
    assert "<script" in text
    assert not re.search(r"""src\s*=\s*["']https?://""", text)


@pytest.mark.browser
def test_gait_page_screenshot_shows_the_walking_figure(
    gait_page: Path, tmp_path: Path, screenshot: Callable[..., np.ndarray]
) -> None:
    early = screenshot(gait_page, tmp_path / "early.png", virtual_time_ms=1500)
    later = screenshot(gait_page, tmp_path / "later.png", virtual_time_ms=3000)
    for pixels in (early, later):
        red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
        greenish = (green > red + 40) & (green > blue + 20)
        reddish = (red > green + 60) & (red > blue + 60)
        assert greenish.sum() > 500 and reddish.sum() > 500
    # The figure walks: the legs are elsewhere 1.5 s later.
    changed = np.abs(early - later).sum(axis=2) > 60
    assert changed.sum() > 1000


@pytest.fixture(scope="module")
def encounter_page(encounter: EncounterRecord, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_encounter_page(encounter, tmp_path_factory.mktemp("encounter") / "replay.html")


def test_encounter_page_is_offline(encounter_page: Path) -> None:
    text = encounter_page.read_text(encoding="utf-8")
    assert "<script" in text
    assert not re.search(r"""src\s*=\s*["']https?://""", text)


def _robot_yellow(pixels: np.ndarray) -> np.ndarray:
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (red > 150) & (green > 110) & (blue < 90) & (red > green)


@pytest.mark.browser
def test_encounter_replay_shows_the_robot_and_the_walker_moving(
    encounter: EncounterRecord,
    encounter_page: Path,
    tmp_path: Path,
    screenshot: Callable[..., np.ndarray],
) -> None:
    # Two moments while both are in the open: 1.5 s in, and two thirds of the way (at the
    # end the walker may be beside the robot, behind it from the camera).
    later_ms = max(2500, int(1000 * (2 / 3) * encounter.duration_s))
    early = screenshot(encounter_page, tmp_path / "early.png", virtual_time_ms=1500)
    later = screenshot(encounter_page, tmp_path / "later.png", virtual_time_ms=later_ms)
    for pixels in (early, later):
        red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
        greenish = (green > red + 40) & (green > blue + 20)
        assert _robot_yellow(pixels).sum() > 300, "no PowerBot in the picture"
        assert greenish.sum() > 200, "no left leg in the picture"
        assert pixels.std() > 10, "the picture is blank"
    changed = np.abs(early - later).sum(axis=2) > 60
    assert changed.sum() > 1000


def _furniture_brown(pixels: np.ndarray) -> np.ndarray:
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (red > 70) & (green > 0.45 * red) & (green < 0.75 * red) & (blue < 0.55 * green)


def _walker_magenta(pixels: np.ndarray) -> np.ndarray:
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return (red > 110) & (blue > 110) & (green < 0.6 * np.minimum(red, blue))


def _walker_white(pixels: np.ndarray) -> np.ndarray:
    spread = pixels.max(axis=2) - pixels.min(axis=2)
    return (pixels.min(axis=2) > 190) & (spread < 25)


@pytest.mark.browser
def test_an_office_replay_shows_the_furniture_and_every_walker(
    office_encounter: EncounterRecord, tmp_path: Path, screenshot: Callable[..., np.ndarray]
) -> None:
    assert WALKER_RGB[:2] == (0xC030C0, 0xF2F2F2) and FURNITURE_RGB == 0x8B5A2B
    page = write_encounter_page(office_encounter, tmp_path / "office.html")
    pixels = screenshot(page, tmp_path / "office.png", size=(900, 650), virtual_time_ms=4000)
    pixels = pixels[30:]  # below meshcat's "Open Controls" bar
    assert _furniture_brown(pixels).sum() > 3000, "no furniture in the picture"
    assert _walker_magenta(pixels).sum() > 150, "the second walker (magenta) is not drawn"
    assert _walker_white(pixels).sum() > 150, "the third walker (white) is not drawn"
    assert _robot_yellow(pixels).sum() > 300, "no PowerBot in the picture"
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    assert ((green > red + 40) & (green > blue + 20)).sum() > 100, "no pedestrian's left leg"


@pytest.mark.browser
def test_a_scene_page_shows_its_furniture(
    tmp_path: Path, screenshot: Callable[..., np.ndarray]
) -> None:
    page = write_scene_page(Scene.preset("office"), tmp_path / "scene.html")
    pixels = screenshot(page, tmp_path / "scene.png", size=(900, 650), virtual_time_ms=3000)[30:]
    assert _furniture_brown(pixels).sum() > 500
    empty = write_scene_page(Scene.preset("empty"), tmp_path / "empty.html")
    nothing = screenshot(empty, tmp_path / "empty.png", size=(900, 650), virtual_time_ms=3000)[30:]
    assert _furniture_brown(nothing).sum() < 20
