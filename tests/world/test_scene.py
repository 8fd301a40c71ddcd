"""Scenes: item footprints, which item a beam hit, clearance, files, presets."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from robot.laser import LaserScanner, LaserSpec
from world import SCENES, Box, Chair, Pole, Scene, SceneError, Table, UnknownScene, Wall


def test_items_stand_where_real_furniture_stands() -> None:
    circles, segments = Table((2.0, 1.0), (1.6, 0.8), square_legs=False, leg_m=0.06).geometry()
    assert segments.shape == (0, 2, 2)
    np.testing.assert_allclose(np.sort(circles[:, 0]), [1.265, 1.265, 2.735, 2.735])
    np.testing.assert_allclose(circles[:, 2], 0.03)
    _, sides = Table((0.0, 0.0), yaw_rad=math.pi / 2).geometry()  # square legs, turned
    assert sides.shape == (16, 2, 2)
    corners = sides[:, 0, :]
    assert np.ptp(corners[:, 1]) == pytest.approx(1.6 - 2 * 0.065 + 0.05)  # along y now
    chair, _ = Chair((0.0, 0.0), size_m=0.45).geometry()
    spacing = np.hypot(*(chair[0, :2] - chair[1, :2]))
    assert spacing == pytest.approx(0.45 - 2 * (0.02 + 0.014))
    _, box = Box((1.0, 1.0), (0.8, 0.4)).geometry()
    # Anticlockwise sides: the signed area of the outline is positive and is the box's.
    x, y = box[:, 0, 0], box[:, 0, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(0.32)


def test_scene_distance_is_the_analytic_clearance() -> None:
    scene = Scene("s", (Wall((0.0, 2.0), (4.0, 2.0)), Pole((1.0, -1.0), 0.1)))
    points = np.array([[2.0, 0.0], [5.0, 2.0], [1.0, -0.5], [1.0, -1.0]])
    np.testing.assert_allclose(scene.distance(points), [math.sqrt(2) - 0.1, 1.0, 0.4, 0.0])
    assert Scene("none").distance(points).tolist() == [math.inf] * 4


def test_polygon_clearance_is_shapely_s_distance() -> None:
    shapely = pytest.importorskip("shapely")
    from shapely.geometry import LineString, Point, Polygon

    rng = np.random.default_rng(5)
    scene = Scene.preset("office")
    reference = [Point(x, y).buffer(r, 256) for x, y, r in scene.circles] + [
        LineString(segment) for segment in scene.segments
    ]
    union = shapely.union_all(reference)
    for _ in range(200):
        x, y = rng.uniform(-2.5, 9.5), rng.uniform(-4.5, 5.5)
        yaw = rng.uniform(-math.pi, math.pi)
        half = np.array([[-0.45, -0.33], [0.45, -0.33], [0.45, 0.33], [-0.45, 0.33]])
        c, s = math.cos(yaw), math.sin(yaw)
        corners = half @ np.array([[c, s], [-s, c]]) + (x, y)
        expected = Polygon(corners).distance(union)
        # The circles are 256-gons in shapely: within 0.1 mm of the true circle.
        assert scene.polygon_clearance(corners) == pytest.approx(expected, abs=2e-4)
    assert Scene("none").polygon_clearance(half) == math.inf
    with pytest.raises(ValueError, match="3 corners"):
        scene.polygon_clearance(half[:2])


def test_each_beam_names_the_item_it_hit() -> None:
    wall, pole = Wall((3.0, -5.0), (3.0, 5.0)), Pole((1.5, 0.0), 0.2)
    scene = Scene("s", (wall, pole))
    scanner = LaserScanner(LaserSpec.preset("sick-lms200-1deg", noise_sigma_m=0.0))
    ranges, hit = scanner.true_ranges((0.0, 0.0, 0.0), np.zeros((0, 2, 2)), scene)
    angles = scanner.spec.angles_rad
    owner = scene.owner(np.where(hit < len(scene.segments), hit, -1), hit - len(scene.segments))
    ahead = np.abs(angles) < math.asin(0.2 / 1.5) - 0.01
    assert (owner[ahead] == 1).all()
    np.testing.assert_allclose(ranges[ahead], 1.5 * np.cos(angles[ahead])
                               - np.sqrt(0.04 - (1.5 * np.sin(angles[ahead])) ** 2))  # fmt: skip
    beside = (np.abs(angles) > 0.2) & (np.abs(angles) < math.atan2(5.0, 3.0))
    assert (owner[beside] == 0).all()
    np.testing.assert_allclose(ranges[beside], 3.0 / np.cos(angles[beside]))
    assert (owner[np.abs(angles) > math.atan2(5.0, 3.0) + 0.01] == -1).all()


def test_scene_files_round_trip_and_name_their_errors(tmp_path: Path) -> None:
    office = Scene.preset("office")
    path = office.save(tmp_path / "office.toml")
    again = Scene.from_toml(path)
    assert again.name == "office"
    assert sorted(map(repr, again.items)) == sorted(map(repr, office.items))  # kind by kind
    assert again.to_toml() == office.to_toml()
    np.testing.assert_array_equal(Scene.from_toml(again.save(path)).segments, again.segments)
    bad = tmp_path / "bad.toml"
    cases = {
        "[[sofa]]\ncentre = [0, 0]\n": "unknown items ['sofa']",
        "[[chair]]\ncentre = [0, 0]\ncolour = 1\n": "chair 1: unknown field 'colour'",
        "[[pole]]\ncentre = [0, 0]\nradius_m = -1\n": "pole 1: pole radius_m must be in",
        "[[wall]]\nstart = [0, 0]\n": "wall 1:",
        "[[table]]\ncentre = [0, 0]\nyaw_deg = 'north'\n": "yaw_deg must be a number",
        "name = \n": "not a TOML scene file",
    }
    for text, message in cases.items():
        bad.write_text(text)
        with pytest.raises(SceneError, match=message.replace("[", r"\[").replace("]", r"\]")):
            Scene.from_toml(bad)
    with pytest.raises(UnknownScene, match="scenes: corridor, empty, office"):
        Scene.preset("kitchen")


@pytest.mark.parametrize("name", sorted(SCENES))
def test_presets_leave_the_encounter_band_free(name: str) -> None:
    scene = Scene.preset(name)
    x, y = np.meshgrid(np.linspace(-1.0, 7.0, 81), np.linspace(-1.2, 1.2, 25))
    clearance = scene.distance(np.column_stack([x.ravel(), y.ravel()]))
    assert clearance.min() > 0.0
    # Behind the robot too, where the encounter's walker goes on (15 s at up to 1.5 m/s).
    x, y = np.meshgrid(np.linspace(-18.0, -1.0, 171), np.linspace(-1.0, 1.0, 21))
    assert scene.distance(np.column_stack([x.ravel(), y.ravel()])).min() > 0.0
    if name == "office":
        kinds = scene.kinds
        assert kinds.count("wall") >= 3 and kinds.count("furniture") >= 15
