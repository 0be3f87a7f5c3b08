"""Generic accessors of a solid's shape: layers seen from above, roundness, and the yaw a camera can tell."""

from __future__ import annotations

import math

import pytest

from schemas.shapes import (
    BoxGeometry,
    CylinderGeometry,
    GearGeometry,
    MeshGeometry,
    PlateGeometry,
    ShaftGeometry,
    footprint_period,
    is_round,
    tiers,
    wrap_period,
)


def test_a_compound_gear_has_a_tier_per_gear_every_other_shape_one() -> None:
    gear = GearGeometry(radius=0.04, thickness=0.012, bore_radius=0.0075, teeth=32, layers=((0.022, 0.012, 18),))
    low, high = tiers(gear)
    assert (low.top, high.top) == (0.012, pytest.approx(0.024))
    assert low.half[0] == pytest.approx(0.04 * (1 + 2 / 32)) and low.area == pytest.approx(math.pi * 0.04**2)
    assert high.rim == pytest.approx(0.022 - 0.25 * 0.022 / 18)
    (box,) = tiers(BoxGeometry(size=(0.05, 0.03, 0.025)))
    assert box == (0.025, (0.025, 0.015), pytest.approx(0.0015), 0.0)
    (drum,) = tiers(CylinderGeometry(radius=0.02, height=0.03))
    assert drum.half == (0.02, 0.02) and drum.rim == 0.02
    (mesh,) = tiers(MeshGeometry(file="x.stl", size=(0.1, 0.2, 0.03)))
    assert mesh.half == (0.05, 0.1)


def test_the_yaw_a_camera_can_tell_follows_the_outline() -> None:
    assert is_round(ShaftGeometry(shape="pin", radius=0.005, height=0.04))
    assert footprint_period(CylinderGeometry(radius=0.02, height=0.03)) == 0.0
    assert footprint_period(PlateGeometry(size=(0.06, 0.06, 0.01))) == pytest.approx(math.pi / 2)
    assert footprint_period(PlateGeometry(shape="bar", size=(0.024, 0.11, 0.008))) == pytest.approx(math.pi)
    assert footprint_period(MeshGeometry(file="x.stl", size=(0.1, 0.2, 0.03))) == pytest.approx(math.pi)


@pytest.mark.parametrize(
    ("angle", "period", "wrapped"),
    [(3.0, math.pi, 3.0 - math.pi), (-math.pi / 2, math.pi, math.pi / 2), (1.0, math.pi / 2, 1.0 - math.pi / 2),
     (2.0, 0.0, 2.0), (4.0, 2 * math.pi, 4.0 - 2 * math.pi)],
)  # fmt: skip
def test_wrap_period(angle: float, period: float, wrapped: float) -> None:
    assert wrap_period(angle, period) == pytest.approx(wrapped)
