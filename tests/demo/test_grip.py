"""How the demonstrator's hand takes a part, for any shape the scene schema allows."""

from __future__ import annotations

import math

import pytest

from demo.motion import Placement, yaw_quat
from demo.scene import FINGER_RADIUS, part_grip
from schemas.shapes import BoxGeometry, CylinderGeometry
from specs import load_scene

START = Placement((0.3, 0.0, 0.0), yaw_quat(0.4))


def test_a_gear_is_pinched_across_its_tip_circle_turning_with_it() -> None:
    scene = load_scene("gearset")
    gear = scene.object("gear3").geometry
    grip = part_grip(scene, "gear3", START)
    assert grip.spread == pytest.approx(gear.radius * (1 + 2 / gear.teeth) + FINGER_RADIUS)  # type: ignore[union-attr]
    assert grip.yaw == pytest.approx(-0.4)


def test_a_plate_is_pinched_across_its_x_extent() -> None:
    scene = load_scene("cranfield")
    grip = part_grip(scene, "separator", START)
    assert grip.spread == pytest.approx(0.03 + FINGER_RADIUS)
    assert grip.yaw == 0.0


@pytest.mark.parametrize(
    ("geometry", "spread"),
    [(BoxGeometry(size=(0.04, 0.02, 0.03)), 0.02), (CylinderGeometry(radius=0.015, height=0.05), 0.015)],
)
def test_boxes_and_cylinders_are_taken_too(geometry: BoxGeometry | CylinderGeometry, spread: float) -> None:
    scene = load_scene("cranfield")
    objects = tuple(o.model_copy(update={"geometry": geometry}) if o.id == "separator" else o for o in scene.objects)
    grip = part_grip(scene.model_copy(update={"objects": objects}), "separator", START)
    assert grip.spread == pytest.approx(spread + FINGER_RADIUS)
    assert grip.height > 0.5 * (0.03 if isinstance(geometry, BoxGeometry) else 0.05)
    assert math.isfinite(grip.yaw)
