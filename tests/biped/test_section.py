"""Leg cross-sections against trimesh's own mesh slicing."""

from __future__ import annotations

import numpy as np
import pytest

from biped.model import HumanModel
from biped.section import LegSectioner
from biped.trajectory import GaitTrajectory


def _trimesh_reference(
    human: HumanModel, q: np.ndarray, side: str, height: float
) -> tuple[float, np.ndarray]:
    """Sum of areas and area-weighted centroid of trimesh's sections of the leg's meshes."""
    meshes = human.leg_meshes()
    areas, moments = 0.0, np.zeros(2)
    for link in (f"{side}_upperleg", f"{side}_lowerleg", f"{side}_foot_segment"):
        mesh = meshes[link].copy()
        mesh.apply_transform(human.transform_frame_to_world(q, link))
        section = mesh.section(plane_origin=[0, 0, height], plane_normal=[0, 0, 1])
        if section is None:
            continue
        for polygon in section.to_2D(to_2D=np.eye(4))[0].polygons_full:
            areas += polygon.area
            moments += polygon.area * np.array(polygon.centroid.coords[0])
    return areas, moments / areas


@pytest.mark.parametrize("height_m", [0.05, 0.1, 0.3])
def test_sections_match_trimesh_slicing(human: HumanModel, height_m: float) -> None:
    q = human.neutral_configuration()
    q[7 + 3] = 0.6  # bend the left knee
    sections = LegSectioner(human).sections(q, height_m)
    for side in ("left", "right"):
        area, centroid = _trimesh_reference(human, q, side, height_m)
        assert sections[side].area_m2 == pytest.approx(area, rel=1e-9)
        np.testing.assert_allclose(sections[side].centroid, centroid, atol=1e-9)


def test_outline_runs_counter_clockwise_and_lies_on_the_leg(human: HumanModel) -> None:
    q = human.neutral_configuration()
    section = LegSectioner(human).sections(q, 0.1)["left"]
    assert section.area_m2 > 0.0
    ankle = human.transform_frame_to_world(q, "left_foot_segment")[:2, 3]
    assert np.linalg.norm(section.centroid - ankle) < 0.08
    assert section.centroid[1] > 0  # the left leg is at +y


def test_a_plane_above_the_legs_cuts_nothing(human: HumanModel) -> None:
    section = LegSectioner(human).sections(human.neutral_configuration(), 1.5)["right"]
    assert section.is_empty
    assert np.isnan(section.centroid).all()


def test_outline_chains_into_closed_counter_clockwise_loops(human: HumanModel) -> None:
    section = LegSectioner(human).sections(human.neutral_configuration(), 0.1)["right"]
    loops = section.polygons()
    assert sum(len(loop) for loop in loops) == len(section.segments)
    areas = []
    for loop in loops:
        x, y = loop[:, 0], loop[:, 1]
        areas.append(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    assert all(area > 0 for area in areas)
    assert sum(areas) == pytest.approx(section.area_m2, rel=1e-9)


def test_the_compiled_cut_gives_the_numpy_forms_segments(
    human: HumanModel, walk: GaitTrajectory
) -> None:
    sectioner = LegSectioner(human)
    times = np.linspace(walk.time_s[0], walk.time_s[-1], 40)
    for t in times:
        q = walk.configuration_at(float(t))
        for height_m in (0.02, 0.1, 0.35, 0.7):
            compiled = sectioner.sections(q, height_m)
            numpy_ = sectioner.sections(q, height_m, compiled=False)
            for side in ("left", "right"):
                a, b = compiled[side], numpy_[side]
                assert a.segments.shape == b.segments.shape
                np.testing.assert_allclose(a.segments, b.segments, rtol=0, atol=1e-12)
                assert a.area_m2 == pytest.approx(b.area_m2, rel=0, abs=1e-14)
                np.testing.assert_allclose(a.centroid, b.centroid, rtol=0, atol=1e-12)
    # and a plane above the legs cuts nothing in either
    above = sectioner.sections(walk.configuration_at(float(times[0])), 5.0)
    assert above["left"].is_empty and above["right"].is_empty
    assert np.isnan(above["left"].centroid).all()
