"""Visual evidence for an assembly that is no gearset (issue 28.4): the Cranfield-style pendulum, whose parts are
square plates and a bar with holes that go over pegs and a shaft, and a front plate laid on raised supports.

Videos come from the project's demo renderer with a silent sound track (the evidence never hears it); only the
tests read the ground truth. Sites, resting poses and target names are read from the scene's features alone, so
the unit tests below also run them on shapes no shipped scene has (a bar with its hole at one end, a loose pin).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from demo.values import DemoTruth, Narration, Sentence
from evidence.camera import fixed_outline
from evidence.render import initial_state
from evidence.sites import name_target, placement, sites
from evidence.study import match_steps
from evidence.visual import visual_evidence
from schemas.scene import Scene, SceneObject
from schemas.task import Subtask
from specs import load_assembly, load_scene

STEP_S = 3.5
"""Each step's sentence slot in the silent narration (the hand's reach, place and retreat fit in it)."""


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene("cranfield")


def _narration(name: str, steps: tuple[Subtask, ...]) -> Narration:
    rate = 16000
    sentences = tuple(
        Sentence(text=f"step {i + 1}", start_s=0.5 + STEP_S * i, end_s=0.5 + STEP_S * (i + 1) - 0.3, step=i)
        for i in range(len(steps))
    )
    duration = 0.5 + STEP_S * len(steps) + 1.0
    audio = np.zeros(int(duration * rate), dtype=np.float32)
    return Narration(id=name, language="en", steps=steps, sentences=sentences, sample_rate=rate, audio=audio)


WHOLE = tuple(load_assembly("cranfield_5").steps)
"""The whole assembly: separator, left spacer, right spacer, pendulum, front plate."""
REORDERED = (
    Subtask(skill="insert", part="pendulum", target="pendulum_shaft"),
    Subtask(skill="insert", part="right_spacer", target="right_peg"),
    Subtask(skill="insert", part="separator", target="left_peg"),
    Subtask(skill="insert", part="left_spacer", target="left_peg"),
)
RENDERS = {
    # the renderer's defaults (640×480, 24 fps): the 3 cm spacer on the separator changed too few pixels of the
    # 80-px motion thumbnail to count as a new arrangement, and with it every later step was misread (2 of 5)
    "whole_640": (WHOLE, 24, (640, 480), "demo"),
    "reordered_320": (REORDERED, 8, (320, 240), "demo"),
    "whole_realsense": (WHOLE, 8, (320, 240), "realsense"),
}


@pytest.fixture(scope="module")
def rendered(scene: Scene, tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, DemoTruth]]:
    from demo.render import DemoOptions, render_demo

    out = tmp_path_factory.mktemp("cranfield_demos")
    videos = {}
    for name, (steps, fps, (w, h), camera) in RENDERS.items():
        video = out / f"{name}.mp4"
        options = DemoOptions(fps=fps, width=w, height=h, camera=camera)
        videos[name] = (video, render_demo(_narration(name, steps), video, scene=scene, options=options))
    return videos


@pytest.mark.parametrize("name", sorted(RENDERS))
def test_every_demonstrated_step_is_found_with_its_target(
    name: str, rendered: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    video, truth = rendered[name]
    evidence = visual_evidence(video, scene)
    steps = [(s.part, s.target) for s in truth.steps]
    assert evidence.used and evidence.camera == RENDERS[name][3], evidence.reason
    assert [(m.part, m.target) for m in evidence.movements] == steps
    assert match_steps(evidence, steps) == {"part": 1.0, "part_target": 1.0, "count_ok": 1.0}
    for m, timing in zip(evidence.movements, truth.step_timings, strict=True):
        assert m.start_s <= timing.settled_s + 0.5 and m.end_s >= timing.settled_s - 0.2, (m, timing)
        assert m.confidence >= 0.5


def test_sites_are_the_pegs_the_shaft_and_the_support_face(scene: Scene) -> None:
    by_name = {s.name: s for s in sites(scene)}
    assert set(by_name) == {"left_peg", "pendulum_shaft", "right_peg"}
    assert by_name["pendulum_shaft"].objects == ("pendulum_shaft", "back_plate")  # the face is centred on the shaft
    assert by_name["left_peg"].xy == pytest.approx((0.55, 0.09))


def test_resting_poses_and_targets_follow_the_features(scene: Scene) -> None:
    by_name = {s.name: s for s in sites(scene)}
    state = initial_state(scene)
    on_peg = placement(scene, "separator", by_name["left_peg"], state)
    assert on_peg.mode == "axis" and on_peg.onto == "left_peg"
    assert (on_peg.pose.x, on_peg.pose.y, on_peg.pose.z) == pytest.approx((0.55, 0.09, 0.012))  # on the back plate
    assert on_peg.pose.yaw == pytest.approx(0.3)  # a round fit leaves the turn as it was
    state["separator"] = on_peg.pose
    spacer = placement(scene, "left_spacer", by_name["left_peg"], state)
    assert spacer.pose.z == pytest.approx(0.012 + 0.010)  # on the separator
    assert name_target(scene, "left_spacer", by_name["left_peg"], state) == ("left_peg", True)
    front = placement(scene, "front_plate", by_name["pendulum_shaft"], state)
    assert front.mode == "face" and front.onto == "back_plate"  # placed on the supports, not threaded on the shaft
    assert name_target(scene, "front_plate", by_name["pendulum_shaft"], state) == ("back_plate", True)
    assert name_target(scene, "pendulum", by_name["pendulum_shaft"], state) == ("pendulum_shaft", True)
    assert name_target(scene, "pendulum", by_name["left_peg"], state) == ("separator", False)  # seen, not allowed


def _with(scene: Scene, *objects: SceneObject) -> Scene:
    return scene.model_copy(update={"objects": (*scene.objects, *objects)})


def test_a_hole_off_the_centre_and_a_pin_rest_where_their_features_say(scene: Scene) -> None:
    """Shapes no shipped scene has: a bar whose hole is at one end goes over the shaft with that end; a pin goes
    into a fixed block's through-hole down to the table, not onto the block's top."""
    arm = SceneObject.model_validate(
        {"id": "arm", "kind": "part", "pose": {"position": [0.3, 0.3, 0.0], "yaw": math.pi / 2},
         "geometry": {"shape": "bar", "size": [0.02, 0.10, 0.008], "holes": [[0.0, 0.04]], "hole_radius": 0.0085}}
    )  # fmt: skip
    pin = SceneObject.model_validate(
        {"id": "pin", "kind": "part", "pose": {"position": [0.2, 0.3, 0.0]},
         "geometry": {"shape": "pin", "radius": 0.004, "height": 0.03}}
    )  # fmt: skip
    block = SceneObject.model_validate(
        {"id": "block", "kind": "fixed", "pose": {"position": [0.4, 0.25, 0.0]},
         "geometry": {"shape": "plate", "size": [0.04, 0.04, 0.02], "holes": [[0.0, 0.0]], "hole_radius": 0.005}}
    )  # fmt: skip
    odd = _with(scene, arm, pin, block)
    by_name = {s.name: s for s in sites(odd)}
    assert by_name["block"].xy == pytest.approx((0.4, 0.25))
    state = initial_state(odd)
    over = placement(odd, "arm", by_name["pendulum_shaft"], state).pose
    assert (over.x, over.y) == pytest.approx((0.55 + 0.04, 0.0))  # its hole (0, 0.04), turned by 90°, on the axis
    into = placement(odd, "pin", by_name["block"], state)
    assert into.mode == "axis" and into.onto == "block"
    assert (into.pose.x, into.pose.y, into.pose.z) == pytest.approx((0.4, 0.25, 0.0))
    assert name_target(odd, "pin", by_name["block"], state) == ("block", False)  # no constraint names it


def test_the_camera_is_registered_on_every_fixed_object(scene: Scene) -> None:
    outline = fixed_outline(scene)
    assert outline[:, 2].max() == pytest.approx(0.012 + 0.05)  # the shaft's top
    assert outline[:, 1].min() == pytest.approx(-0.14) and outline[:, 1].max() == pytest.approx(0.14)
