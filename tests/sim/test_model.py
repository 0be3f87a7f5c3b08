"""The composed gearset world: names, physics without warnings, bores that fit, cameras that render."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from schemas.scene import GearGeometry
from sim.model import DEFAULT_CAMERAS, build_model
from sim.shapes import ring_boxes
from sim.world import SimWorld
from specs import load_scene


@pytest.fixture(scope="module")
def world() -> SimWorld:
    w = SimWorld()
    w.step_physics(500)  # one simulated second, the arm holding home
    return w


def test_every_scene_object_is_a_named_body(world: SimWorld) -> None:
    bodies = set(world.names("body"))
    scene = load_scene()
    for obj in scene.objects:
        if obj.kind in ("part", "fixed") or obj.id == "wide_gripper":
            assert obj.id in bodies, obj.id
    assert {"link0", "hand", "left_finger", "right_finger"} <= bodies
    assert set(world.names("camera")) == {c.name for c in DEFAULT_CAMERAS} == {"realsense", "demo"}
    assert {"tcp", "wide_gripper_tcp"} <= set(world.names("site"))


def test_arm_has_gravity_compensation_and_holds_home(world: SimWorld) -> None:
    m = world.model
    for name in ("link1", "link4", "link7", "hand"):
        assert m.body_gravcomp[m.body(name).id] == 1.0
    q = np.array([world.data.joint(f"joint{i}").qpos[0] for i in range(1, 8)])
    assert np.allclose(q, [0, 0, 0, -1.57079, 0, 1.57079, -0.7853], atol=2e-3)


def test_steps_without_warnings_and_parts_rest_where_the_scene_says(world: SimWorld) -> None:
    assert world.warnings() == {}
    for part in load_scene().ids("part"):
        pos, _ = world.body_pose(part)
        spec = load_scene().object(part).pose.position
        assert np.allclose(pos, spec, atol=2e-3), part


def test_gear_bores_leave_a_clearance_around_the_shaft() -> None:
    scene = load_scene()
    shaft_r = scene.object("shaft1").geometry.radius  # type: ignore[union-attr]
    for part in ("gear1", "compound_gear", "gear2", "gear3"):
        g = scene.object(part).geometry
        assert isinstance(g, GearGeometry)
        boxes = ring_boxes(g.bore_radius, g.radius * 0.9, 0.0, g.thickness)
        # the inner face of every box is at the bore radius: the bore's apothem
        inner = [np.hypot(*b.pos[:2]) - b.half[0] for b in boxes]
        assert np.allclose(inner, g.bore_radius)
        assert g.bore_radius - shaft_r == pytest.approx(0.0015)


def test_world_without_robot_has_parts_and_cameras_but_no_arm() -> None:
    m = build_model(with_robot=False)
    names = {m.body(i).name for i in range(m.nbody)}
    assert "gear1" in names and "cover_plate" in names and "link0" not in names
    assert m.camera("demo").id >= 0


def test_renders_rgb_depth_and_segmentation(world: SimWorld) -> None:
    rgb = world.render("realsense")
    assert rgb.shape == (480, 640, 3) and rgb.dtype == np.uint8 and rgb.std() > 10
    depth = world.render("realsense", depth=True)
    assert depth.dtype == np.float32 and 0.3 < float(np.median(depth.astype(np.float64))) < 2.0
    seg = world.render("realsense", segmentation=True)
    geom_ids = set(np.unique(seg[..., 0][seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)]).tolist())
    bodies = {world.model.body(world.model.geom_bodyid[g]).name for g in geom_ids}
    assert {"gear1", "gear2", "gear3", "compound_gear", "base_plate", "shaft2"} <= bodies
    with pytest.raises(Exception, match="unknown camera"):
        world.render("nope")
