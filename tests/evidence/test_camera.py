"""Evidence that knows when it does not apply: the camera is registered on the fixed objects, or the evidence abstains.

Videos are real: demonstrations rendered by the project's renderer (MuJoCo, 8 fps, 320×240) from named and unnamed
cameras, and footage of moving shapes that is no gearset at all (with a shared narration as its sound track). Only
the tests read the ground truth, to render and to score.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from demo.values import DemoTruth
from evidence.camera import MAX_FIT_ERROR, fit_error, register_camera
from evidence.render import StateRenderer, initial_state
from evidence.visual import visual_evidence
from schemas.evidence import Movement, VisualEvidence, usable
from schemas.scene import Scene, Viewpoint
from sim.model import CameraSpec
from specs import load_scene
from tests.evidence.footage import shapes_footage

FAR = Viewpoint(name="far_low", position=(0.45, -0.80, 0.12), target=(0.55, 0.0, 0.03), fovy=45.0)
"""A camera at table height from the demonstrator's side: far from every named camera of the scene."""
NEAR_SIDE = Viewpoint(name="near_side", position=(0.56, 0.60, 0.53), target=(0.48, 0.02, 0.0), fovy=43.0)
"""A tripod a few centimetres and degrees off the scene's ``side`` viewpoint, with another lens."""


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def demo_09(
    shared_dir: Path, scene: Scene, tmp_path_factory: pytest.TempPathFactory
) -> dict[str, tuple[Path, DemoTruth]]:
    """demo_09 (German, two steps) rendered from the demo camera, two other named cameras, a pose near ``side``
    and the far camera; the last two only exist in the copy of the scene used to render."""
    from demo.audio import load_narration
    from demo.render import DemoOptions, render_demo

    narration = load_narration(shared_dir / "narrations" / "demo_09.yaml", scene)
    filmed = scene.model_copy(update={"viewpoints": (*scene.viewpoints, FAR, NEAR_SIDE)})
    out = tmp_path_factory.mktemp("viewpoints")
    videos = {}
    for camera in ("demo", "opposite", "realsense", NEAR_SIDE.name, FAR.name):
        video = out / f"demo_09_{camera}.mp4"
        options = DemoOptions(fps=8, width=320, height=240, camera=camera)
        videos[camera] = (video, render_demo(narration, video, scene=filmed, options=options))
    return videos


def _steps(truth: DemoTruth) -> list[tuple[str, str]]:
    return [(s.part, s.target) for s in truth.steps]


def test_a_demo_from_the_demo_camera_registers_as_demo(
    demo_09: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    video, truth = demo_09["demo"]
    evidence = visual_evidence(video, scene)
    assert evidence.used and evidence.camera == "demo"
    assert evidence.fit_error is not None and evidence.fit_error < 0.01
    assert [(m.part, m.target) for m in evidence.movements] == _steps(truth)
    assert evidence.camera_pose is not None and evidence.camera_pose.position == (0.0, 0.0, 0.75)
    assert evidence.summary().startswith("visual evidence used: footage registered to camera 'demo'")


@pytest.mark.parametrize("camera", ["opposite", "realsense"])
def test_a_demo_from_another_named_camera_registers_it_and_finds_the_movements(
    camera: str, demo_09: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    """``opposite`` and ``realsense`` look from across the table: left and right swap in the image."""
    video, truth = demo_09[camera]
    evidence = visual_evidence(video, scene)
    assert evidence.used and evidence.camera == camera, evidence.summary()
    assert [(m.part, m.target) for m in evidence.movements] == _steps(truth)
    assert min(m.confidence for m in evidence.movements) >= 0.5


def test_a_camera_near_a_viewpoint_is_refined_to_a_pose_close_to_it(
    demo_09: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    """Filmed from a pose that is no named camera, a few cm and degrees off ``side``: the fit starts at ``side``,
    refines the pose, and the movements come from renders of the refined camera."""
    video, truth = demo_09[NEAR_SIDE.name]
    evidence = visual_evidence(video, scene)
    assert evidence.used and evidence.camera == "side", evidence.summary()
    assert evidence.fit_error is not None and evidence.fit_error <= MAX_FIT_ERROR
    assert "refined near 'side'" in evidence.summary()
    pose = evidence.camera_pose
    assert pose is not None
    assert math.dist(pose.target[:2], NEAR_SIDE.target[:2]) < 0.02  # looks at the same point…
    assert _direction(pose.position, pose.target) == pytest.approx(
        _direction(NEAR_SIDE.position, NEAR_SIDE.target), abs=0.05
    )
    assert ("gear1", "shaft1") in [(m.part, m.target) for m in evidence.movements]
    moved = [(m.part, m.target) for m in evidence.movements if m.target is not None]
    assert moved == [s for s in _steps(truth) if s in moved]  # what it names, it names in order and right


def _direction(position: tuple[float, float, float], target: tuple[float, float, float]) -> np.ndarray:
    d = np.subtract(position, target)
    return d / np.linalg.norm(d)


def test_footage_from_a_camera_far_from_every_viewpoint_abstains(
    demo_09: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    """The gearset itself, seen at table height from the demonstrator's side: no named camera is near it, and a
    local refinement cannot get there. The evidence says so rather than reading wrong movements."""
    video, _ = demo_09[FAR.name]
    evidence = visual_evidence(video, scene)
    assert not evidence.used and evidence.movements == () and evidence.camera is None
    assert evidence.fit_error is not None and evidence.fit_error > MAX_FIT_ERROR
    assert "footage does not match the scene" in evidence.reason
    assert evidence.summary().startswith("visual evidence not used: footage does not match the scene (fit error")
    assert usable(evidence) is None


def test_a_narration_over_unrelated_footage_abstains(shared_dir: Path, scene: Scene, tmp_path: Path) -> None:
    """Moving coloured shapes on a noise background, still between moves, with a shared narration as sound."""
    video = shapes_footage(tmp_path / "shapes.mp4", shared_dir / "narrations" / "demo_05.wav")
    evidence = visual_evidence(video, scene)
    assert not evidence.used and evidence.movements == ()
    assert evidence.fit_error is not None and evidence.fit_error > 2 * MAX_FIT_ERROR
    assert evidence.reason.startswith(f"footage does not match the scene (fit error {evidence.fit_error:.2f} > 0.05")
    assert evidence.source == "video:shapes.mp4"


def test_footage_without_any_still_stretch_abstains(scene: Scene, tmp_path: Path) -> None:
    from frontend.media_writer import write_video

    rng = np.random.default_rng(3)
    frames = [rng.integers(0, 255, (48, 64, 3), dtype=np.uint8) for _ in range(12)]
    video = write_video(tmp_path / "noise.mp4", frames, fps=8)
    evidence = visual_evidence(video, scene)
    assert not evidence.used and evidence.reason == "the footage holds no still stretch to read"
    assert evidence.summary() == "visual evidence not used: the footage holds no still stretch to read"


def test_a_named_camera_given_is_only_checked(demo_09: dict[str, tuple[Path, DemoTruth]], scene: Scene) -> None:
    """``camera=`` skips the search: the right camera reads the video, the wrong one abstains."""
    video, truth = demo_09["opposite"]
    right = visual_evidence(video, scene, camera="opposite")
    assert right.used and [(m.part, m.target) for m in right.movements] == _steps(truth)
    wrong = visual_evidence(video, scene, camera="demo")
    assert not wrong.used and wrong.movements == () and "nearest camera 'demo'" in wrong.reason


def test_fit_error_ignores_exposure_and_rejects_other_images(scene: Scene) -> None:
    from evidence.camera import fit_region, fixed_outline

    with StateRenderer(scene, 160, 120, camera="side") as r:
        img = r.render(initial_state(scene))
        region = fit_region(r, fixed_outline(scene))
        assert region is not None and 0.05 < float(region.mean()) < 0.9
        darker = np.clip(img.astype(np.float32) * 0.7 + 12.0, 0, 255)
        assert fit_error(img, img.astype(np.float32), region) < 1e-3
        assert fit_error(img, darker, region) < 0.01  # another exposure: the same structure
        noise = np.random.default_rng(0).uniform(0, 255, img.shape).astype(np.float32)
        assert fit_error(img, noise, region) > 0.5
        r.use_camera("demo")
        assert fit_error(r.render(initial_state(scene)), img.astype(np.float32), region) > 0.3  # another view


def test_registration_on_renders_recovers_a_pose_near_a_named_camera(scene: Scene) -> None:
    """A frame rendered from a pose 5 cm and a few degrees off ``demo`` registers near ``demo`` with a fit that
    the named camera alone does not reach."""
    off = CameraSpec("off", pos=(0.05, 0.04, 0.72), target=(0.44, 0.02, 0.0), fovy=48.0)
    with StateRenderer(scene, 320, 240) as r:
        r.set_camera(off)
        frame = r.render(initial_state(scene)).astype(np.float32)
        fit = register_camera(r, scene, initial_state(scene), [frame])
        assert fit.name == "demo" and fit.refined and fit.registered
        r.use_camera("demo")
        named = register_camera(r, scene, initial_state(scene), [frame], only="demo")
        assert not named.registered and named.error > 3 * fit.error
        # the fitted camera projects the shaft tops where the true one does (within a few pixels)
        tops = np.array([[0.55, y, 0.062] for y in (0.085, 0.0, -0.085)])
        r.set_camera(fit.pose)
        fitted = r.project(tops)
        r.set_camera(off)
        assert np.abs(fitted - r.project(tops)).max() < 4.0


def test_projection_inverts_the_pixel_ray(scene: Scene) -> None:
    with StateRenderer(scene, 320, 240, camera="opposite") as r:
        uv = r.project(np.array([[0.55, 0.085, 0.062], [0.30, -0.12, 0.0]]))
        assert r.pixel_to_plane(float(uv[0, 0]), float(uv[0, 1]), 0.062) == pytest.approx((0.55, 0.085), abs=1e-6)
        assert r.pixel_to_plane(float(uv[1, 0]), float(uv[1, 1]), 0.0) == pytest.approx((0.30, -0.12), abs=1e-6)
        behind = r.project(np.array([[2.0, 1.0, 1.0]]))  # behind the camera
        assert np.isnan(behind).all()


def test_evidence_values_say_whether_they_were_used() -> None:
    move = Movement(start_s=1.0, end_s=2.0, part="gear1", target="shaft1")
    old = VisualEvidence(movements=(move,))  # as stored before registration existed
    assert old.used and old.summary() == "visual evidence used: 1 movement(s)" and usable(old) is old
    assert usable(None) is None
    with pytest.raises(ValueError, match="carries no movements; got 1"):
        VisualEvidence(movements=(move,), used=False, reason="x")
    abstained = VisualEvidence(used=False, fit_error=0.41, reason="footage does not match the scene")
    assert VisualEvidence.model_validate_json(abstained.model_dump_json()) == abstained
