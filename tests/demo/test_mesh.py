"""Tooth phase of meshing gears in demonstration videos."""

from __future__ import annotations

import math

import pytest

from demo.mesh import gear_layers, meshing_yaw
from demo.motion import Placement, quat_yaw, yaw_quat
from specs import load_scene


@pytest.fixture(scope="module")
def scene():
    return load_scene()


def _offset(yaw: float, teeth: int, direction: float, phase: float) -> float:
    """Angle from ``direction`` to the nearest feature at ``yaw + (k + phase)·2π/teeth``, in (-p/2, p/2]."""
    p = 2 * math.pi / teeth
    return (yaw + phase * p - direction + 0.5 * p) % p - 0.5 * p


@pytest.mark.parametrize("yaw_a", [0.3, -1.234, 2.0])
def test_inserted_gear_puts_a_gap_where_its_neighbour_has_a_tooth(scene, yaw_a: float) -> None:
    seated = {"gear1": Placement((0.55, 0.085, 0.012), yaw_quat(yaw_a))}
    start = -0.4
    yaw_b = meshing_yaw(scene, "compound_gear", (0.55, 0.0, 0.012), start, seated)
    assert abs(yaw_b - start) <= math.pi / 32 + 1e-9  # at most half a tooth pitch away from where it was
    theta = math.atan2(-0.085, 0.0)  # from gear1 towards the double gear
    tooth_a = _offset(yaw_a, 36, theta, 0.5) * 0.045  # arc offset of gear1's nearest tooth
    gap_b = _offset(yaw_b, 32, theta + math.pi, 0.0) * 0.04  # arc offset of the double gear's nearest gap
    assert tooth_a == pytest.approx(-gap_b, abs=1e-9)  # the same point on the common tangent


def test_gears_that_do_not_touch_keep_their_yaw(scene) -> None:
    seated = {"gear1": Placement((0.55, 0.085, 0.012), yaw_quat(0.3))}
    assert meshing_yaw(scene, "gear3", (0.55, -0.085, 0.012), 0.7, seated) == 0.7  # two shafts away
    assert meshing_yaw(scene, "compound_gear", (0.55, 0.0, 0.2), 0.7, seated) == 0.7  # not at the same height
    assert meshing_yaw(scene, "cover_plate", (0.55, 0.0, 0.012), 0.7, seated) == 0.7  # no gear
    assert quat_yaw(yaw_quat(0.7)) == pytest.approx(0.7)


def test_compound_gear_layers_stack(scene) -> None:
    layers = gear_layers(scene.object("compound_gear").geometry)
    assert layers == ((0.0, 0.012, 0.04, 32), (0.012, 0.024, 0.022, 18))
