"""The gearset as MJCF elements for franky-sim's world: the right bodies, our masses, and name clashes refused."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

import mujoco
import pytest

from sim.errors import SimError
from sim.franky_world import add_gearset, gearset_elements
from sim.model import build_model
from specs import load_scene


def test_parts_and_fixtures_carry_our_masses() -> None:
    scene = load_scene()
    elements = gearset_elements(scene)
    inside = {b.get("name") for top in elements.bodies for b in top.iter("body")}
    # shafts ride on the base plate; the wide gripper is blades on the FR3 fingers and this rack
    assert inside == {o.id for o in scene.objects if o.kind in ("part", "fixed")} | {"wide_gripper_rack"}
    assert {c.get("name") for c in elements.bodies if c.tag == "camera"} == {"realsense", "demo"}
    assert "panda" not in inside and "wide_gripper" not in inside
    ours = build_model(scene, with_robot=False)
    # compile the elements inside a bare world, as franky-sim would, and compare every part's mass
    root = ET.Element("mujoco")
    worldbody = ET.SubElement(root, "worldbody")
    add_gearset(root, worldbody, dataclasses.replace(elements, scene=None))  # no FR3 fingers for the blades here
    theirs = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
    for part in scene.ids("part"):
        assert theirs.body(part).mass[0] == pytest.approx(ours.body(part).mass[0], rel=1e-6), part
        assert theirs.body(part).mass[0] > 0


def test_a_name_the_world_already_has_is_refused() -> None:
    root = ET.Element("mujoco")
    worldbody = ET.SubElement(root, "worldbody")
    ET.SubElement(worldbody, "body", name="gear1")
    with pytest.raises(SimError, match=r"already has \['gear1'\]"):
        add_gearset(root, worldbody, gearset_elements(load_scene()))


def test_the_blades_need_the_fr3s_fingers() -> None:
    root = ET.Element("mujoco")
    worldbody = ET.SubElement(root, "worldbody")
    with pytest.raises(SimError, match="has no body robot0_left_finger to carry a blade"):
        add_gearset(root, worldbody, gearset_elements(load_scene()))
