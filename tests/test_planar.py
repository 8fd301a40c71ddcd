"""Planar poses and transforms against pinocchio's SE3 (rotations about z)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from common.planar import compose, invert, point_to_world, rotation, to_frame, to_world

POSES = [(0.0, 0.0, 0.0), (1.0, -2.0, 0.7), (-3.5, 0.25, -2.9), (0.1, 4.0, np.pi)]


def _se3(pose: tuple[float, float, float]) -> pin.SE3:
    x, y, yaw = pose
    return pin.SE3(pin.utils.rotate("z", yaw), np.array([x, y, 0.0]))


def _planar(placement: pin.SE3) -> tuple[float, float, float]:
    r = placement.rotation
    return placement.translation[0], placement.translation[1], float(np.arctan2(r[1, 0], r[0, 0]))


@pytest.mark.parametrize("pose", POSES)
def test_points_move_as_pinocchio_moves_them(pose: tuple[float, float, float]) -> None:
    points = np.random.default_rng(1).uniform(-5, 5, size=(20, 2))
    expected = np.array([_se3(pose).act(np.array([*p, 0.0]))[:2] for p in points])
    np.testing.assert_allclose(to_world(pose, points), expected, atol=1e-12)
    np.testing.assert_allclose(to_frame(pose, expected), points, atol=1e-12)
    for p, e in zip(points, expected, strict=True):
        np.testing.assert_allclose(point_to_world(pose, *p), e, atol=1e-12)
    np.testing.assert_allclose(rotation(pose[2]), _se3(pose).rotation[:2, :2], atol=1e-15)


@pytest.mark.parametrize("first", POSES)
@pytest.mark.parametrize("second", POSES[1:])
def test_compose_and_invert_are_se3s(
    first: tuple[float, float, float], second: tuple[float, float, float]
) -> None:
    x, y, yaw = compose(first, second)
    ex, ey, eyaw = _planar(_se3(first) * _se3(second))
    np.testing.assert_allclose((x, y), (ex, ey), atol=1e-12)
    assert np.cos(yaw - eyaw) == pytest.approx(1.0, abs=1e-12)
    ix, iy, iyaw = invert(second)
    np.testing.assert_allclose((ix, iy), _planar(_se3(second).inverse())[:2], atol=1e-12)
    assert iyaw == -second[2]
    np.testing.assert_allclose(compose(invert(second), second), 0.0, atol=1e-12)
