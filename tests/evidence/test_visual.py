"""Visual evidence from rendered demonstration videos: which part moved where, scored against the sidecar.

Videos come from the project's own demo renderer (8 fps, 320×240 to stay fast); the evidence is computed
from the MP4 alone and only the test reads the ground truth to score it.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from demo.values import DemoTruth
from evidence.errors import EvidenceError
from evidence.frames import keyframe_runs, still_runs
from evidence.render import PartPose, StateRenderer, initial_state, rest_height
from evidence.search import Site, explained, name_target, sites
from evidence.study import match_steps
from evidence.visual import movements_from_runs, visual_evidence
from schemas.evidence import VisualEvidence
from schemas.media import KeyFrame
from schemas.scene import Scene
from specs import load_domain, load_scene

REPO = Path(__file__).resolve().parents[2]
NARRATIONS = Path(os.environ.get("VIDEO2BT_SHARED", REPO.parent / "shared")) / "narrations"
ONE_PER_LANGUAGE = ("demo_01", "demo_09", "demo_14")  # en: all 5 steps; de: gear + cover plate; zh: one step


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def demos(scene: Scene, tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, DemoTruth]]:
    if not NARRATIONS.is_dir():
        pytest.skip(f"shared narrations not found at {NARRATIONS}")
    from demo.audio import load_narration
    from demo.render import DemoOptions, render_demo

    out = tmp_path_factory.mktemp("evidence_demos")
    options = DemoOptions(fps=8, width=320, height=240)
    rendered = {}
    for demo_id in ONE_PER_LANGUAGE:
        video = out / f"{demo_id}.mp4"
        truth = render_demo(load_narration(NARRATIONS / f"{demo_id}.yaml", scene), video, scene=scene, options=options)
        rendered[demo_id] = (video, truth)
    return rendered


@pytest.mark.parametrize("demo_id", ONE_PER_LANGUAGE)
def test_movements_match_the_demonstrated_steps(
    demo_id: str, demos: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    video, truth = demos[demo_id]
    evidence = visual_evidence(video, scene)
    steps = [(s.part, s.target) for s in truth.steps]
    assert [(m.part, m.target) for m in evidence.movements] == steps
    assert match_steps(evidence, steps) == {"part": 1.0, "part_target": 1.0, "count_ok": 1.0}
    for m, timing in zip(evidence.movements, truth.step_timings, strict=True):
        # the movement spans the hand's work on that step: it overlaps [reach-out, settled] of the truth
        assert m.start_s <= timing.settled_s + 0.5 and m.end_s >= timing.start_s
        assert m.end_s >= timing.settled_s - 0.2, (m, timing)  # seen settled only once it is
        assert m.confidence >= 0.5
    assert evidence.source == f"video:{video.name}"


def test_key_frames_alone_give_the_same_evidence(demos: dict[str, tuple[Path, DemoTruth]], scene: Scene) -> None:
    """Key frames (PNG) taken in the still stretches between steps stand in for the video."""
    import av
    import cv2

    video, truth = demos["demo_09"]
    starts = [t.start_s for t in truth.step_timings]
    times = [0.2, *(t - 0.15 for t in starts[1:]), truth.duration_s - 0.2]  # the hand is out of view then
    frames: dict[float, np.ndarray] = {}
    with av.open(str(video)) as c:
        for f in c.decode(video=0):
            for t in times:
                if t not in frames and f.time is not None and f.time >= t:
                    frames[t] = f.to_ndarray(format="rgb24")
    keyframes = []
    for i, t in enumerate(times):
        ok, png = cv2.imencode(".png", np.ascontiguousarray(frames[t][:, :, ::-1]))
        assert ok
        keyframes.append(KeyFrame(index=i, time_s=t, source="auto", png=png.tobytes()))
    runs = keyframe_runs(keyframes)
    assert [r.start_s for r in runs] == times
    with StateRenderer(scene, 320, 240) as renderer:
        moves = movements_from_runs(runs, scene, renderer)
    assert [(m.part, m.target) for m in moves] == [(s.part, s.target) for s in truth.steps]


VAGUE = {
    "en": ["I take this one and put it there.", "And then this one goes over here."],
    "de": ["Ich nehme das hier und stecke es dort drauf.", "Und dann setze ich dieses hier dort auf."],
    "zh": ["我拿这个放到那里。", "然后把这个放在这儿。"],
}
VAGUE_STEPS = (("insert", "gear3", "shaft3"), ("insert", "gear1", "shaft1"))


@pytest.fixture(scope="module")
def vague_evidence(scene: Scene, tmp_path_factory: pytest.TempPathFactory) -> VisualEvidence:
    """Evidence from a demo of two steps timed to :func:`planning.interpret.transcript_of`'s sentence slots."""
    from demo.render import DemoOptions, render_demo
    from demo.values import Narration, Sentence
    from planning.interpret import transcript_of
    from schemas.task import Subtask

    transcript = transcript_of(VAGUE["en"], "en")
    steps = tuple(Subtask(skill=k, part=p, target=t) for k, p, t in VAGUE_STEPS)
    sentences = tuple(
        Sentence(text=seg.text, start_s=seg.start, end_s=seg.end, step=i) for i, seg in enumerate(transcript.segments)
    )
    rate = 16000
    duration = transcript.segments[-1].end + 1.5
    narration = Narration(
        id="vague", language="en", steps=steps, sentences=sentences, sample_rate=rate,
        audio=np.zeros(int(duration * rate), dtype=np.float32),
    )  # fmt: skip
    video = tmp_path_factory.mktemp("vague") / "vague.mp4"
    render_demo(narration, video, scene=scene, options=DemoOptions(fps=8, width=320, height=240))
    return visual_evidence(video, scene)


@pytest.mark.parametrize("language", sorted(VAGUE))
def test_vague_narration_is_resolved_by_the_evidence(
    language: str, vague_evidence: VisualEvidence, scene: Scene
) -> None:
    """'I take this one and put it there': only the video tells which part and where; the planner gets it right."""
    from planning.errors import PlanningError
    from planning.interpret import interpret_offline, transcript_of

    evidence = vague_evidence
    assert [(m.part, m.target) for m in evidence.movements] == [s[1:] for s in VAGUE_STEPS]
    transcript = transcript_of(VAGUE[language], language)  # type: ignore[arg-type]
    domain = load_domain()
    plan = interpret_offline(transcript, scene, domain, evidence=evidence)
    assert [(s.skill, s.part, s.target) for s in plan.subtasks] == list(VAGUE_STEPS)
    with pytest.raises(PlanningError):  # the words alone name no step
        interpret_offline(transcript, scene, domain)


def test_sites_merge_the_base_plate_with_the_middle_shaft(scene: Scene) -> None:
    by_name = {s.name: s for s in sites(scene)}
    assert set(by_name) == {"shaft1", "shaft2", "shaft3"}
    assert by_name["shaft2"].objects == ("shaft2", "base_plate")
    assert by_name["shaft1"].xy == pytest.approx((0.55, 0.085))


def test_target_naming_follows_the_constraints(scene: Scene) -> None:
    middle = Site("shaft2", (0.55, 0.0), ("shaft2", "base_plate"))
    state = initial_state(scene)
    assert name_target(scene, "compound_gear", middle, state) == ("shaft2", True)
    state["compound_gear"] = PartPose(0.55, 0.0, 0.012)
    assert name_target(scene, "gear2", middle, state) == ("compound_gear", True)  # stacked: engage
    assert name_target(scene, "cover_plate", middle, state) == ("base_plate", True)
    assert name_target(scene, "gear1", middle, state) == ("compound_gear", False)  # seen, but not allowed


def test_rest_height_stacks_on_the_axis(scene: Scene) -> None:
    state = initial_state(scene)
    assert rest_height(scene, "compound_gear", (0.55, 0.0), state) == pytest.approx(0.012)  # on the base plate
    state["compound_gear"] = PartPose(0.55, 0.0, 0.012)
    assert rest_height(scene, "gear2", (0.55, 0.0), state) == pytest.approx(0.012 + 0.024)
    assert rest_height(scene, "gear2", (0.30, 0.30), state) == 0.0  # on the table


def test_still_runs_split_at_motion() -> None:
    def frame(x: int) -> np.ndarray:
        img = np.full((60, 80, 3), 90, np.uint8)
        img[20:40, x : x + 20] = 230
        return img

    xs = [0, 0, 0, 0, 10, 25, 40, 50, 50, 50]
    runs = still_runs((i * 0.25, frame(x)) for i, x in enumerate(xs))
    assert [(r.start_s, r.end_s, r.n_frames) for r in runs] == [(0.0, 0.75, 4), (1.75, 2.25, 3)]
    assert runs[1].image[30, 55].tolist() == [230.0, 230.0, 230.0]


def test_explained_share() -> None:
    before = np.zeros((8, 8, 3), np.uint8)
    after = before.copy()
    after[2:6, 2:6] = 200
    assert explained(before, after, after.astype(np.float32)) == pytest.approx(1.0)
    assert explained(before, after, before.astype(np.float32)) < 0
    assert explained(before, before, after.astype(np.float32)) == 0.0


def test_hypothesis_render_and_physics_settle(scene: Scene) -> None:
    with StateRenderer(scene, 160, 120) as r:
        state = initial_state(scene)
        a = r.render(state)
        state["gear3"] = PartPose(0.55, -0.085, 0.012, -1.1)
        b = r.render(state)
        assert a.shape == (120, 160, 3) and np.abs(a.astype(int) - b.astype(int)).sum() > 0
        plate = r.settle({k: v for k, v in state.items() if k != "cover_plate"}, "cover_plate", PartPose(0.55, 0, 0))
        assert 0.03 < plate.z < 0.07  # rests on the stand-offs / shaft-top height, not on the base plate
        assert plate.quat is not None


def test_bad_inputs(scene: Scene, tmp_path: Path) -> None:
    with pytest.raises(EvidenceError, match="does not exist"):
        visual_evidence(tmp_path / "nope.mp4", scene)
    junk = tmp_path / "junk.mp4"
    junk.write_bytes(b"not a video at all")
    with pytest.raises(EvidenceError, match=r"junk\.mp4"):
        visual_evidence(junk, scene)
    with pytest.raises(EvidenceError, match="unknown camera 'nope'"):
        StateRenderer(scene, 32, 24, camera="nope")
    with pytest.raises(EvidenceError, match="no decodable PNG"):
        keyframe_runs([KeyFrame(index=0, time_s=0.0, source="auto", png=b"xx")])


def test_a_part_put_down_off_site_is_found_without_a_target(scene: Scene) -> None:
    """Renders as observations: gear3 onto its shaft, then gear2 laid on the table where no site is."""
    from evidence.frames import StillRun

    with StateRenderer(scene, 320, 240) as r:
        s0 = initial_state(scene)
        s1 = {**s0, "gear3": PartPose(0.55, -0.085, 0.012, -1.1)}
        s2 = {**s1, "gear2": PartPose(0.42, 0.12, 0.0, 0.9)}
        runs = [StillRun(t, t + 0.5, r.render(s).astype(np.float32), 4) for t, s in ((0, s0), (3, s1), (6, s2))]
        moves = movements_from_runs(runs, scene, r)
        assert [(m.part, m.target) for m in moves] == [("gear3", "shaft3"), ("gear2", None)]
        assert (moves[1].start_s, moves[1].end_s) == (3.5, 6.0)
        # the ray through gear3's pixels meets its mid-height plane at its position
        a, b = r.render(s0), r.render({**s0, "gear3": PartPose(-2.5, -2.5, -0.74)})
        vs, us = np.nonzero(np.abs(a.astype(int) - b.astype(int)).max(axis=2) > 20)
        hit = r.pixel_to_plane(float(us.mean()), float(vs.mean()), 0.006)
        assert hit is not None and hit == pytest.approx((0.40, -0.24), abs=0.004)


def test_two_steps_without_a_pause_and_a_video_starting_mid_motion(scene: Scene) -> None:
    """A long still that no single move explains is explained by two; a first run that does not show ω_0
    (the hand already in view) is not taken as the starting arrangement."""
    from evidence.frames import StillRun

    with StateRenderer(scene, 320, 240) as r:
        s0 = initial_state(scene)
        s2 = {**s0, "gear1": PartPose(0.55, 0.085, 0.012, 0.3), "gear3": PartPose(0.55, -0.085, 0.012, -1.1)}
        busy = r.render(s0).astype(np.float32)
        busy[40:200, 150:260] = 200.0  # something big in view: no arrangement fits this
        runs = [
            StillRun(0.0, 0.3, busy, 3),
            StillRun(1.0, 2.0, r.render(s0).astype(np.float32), 9),
            StillRun(6.0, 7.5, r.render(s2).astype(np.float32), 12),
        ]
        moves = movements_from_runs(runs, scene, r)
    assert sorted((m.part, m.target) for m in moves) == [("gear1", "shaft1"), ("gear3", "shaft3")]
    assert all((m.start_s, m.end_s) == (2.0, 6.0) for m in moves)
    assert all(m.confidence <= 0.5 for m in moves)  # the order of the two is not seen


def test_registration_absorbs_a_shifted_camera_and_other_exposure(
    demos: dict[str, tuple[Path, DemoTruth]], scene: Scene
) -> None:
    """The same video seen 4×3 px off the calibrated camera and 10 % darker still gives the steps."""
    import cv2

    from evidence.frames import decode_frames
    from evidence.search import register

    video, truth = demos["demo_09"]
    shift = np.array([[1.0, 0.0, 4.0], [0.0, 1.0, 3.0]], dtype=np.float32)

    def off(img: np.ndarray) -> np.ndarray:
        moved = cv2.warpAffine(img, shift, (img.shape[1], img.shape[0]), borderMode=cv2.BORDER_REPLICATE)
        return np.clip(moved.astype(np.float32) * 0.9, 0, 255).astype(np.uint8)

    runs = still_runs((t, off(img)) for t, img in decode_frames(video))
    steps = [(s.part, s.target) for s in truth.steps]
    with StateRenderer(scene, 320, 240) as r:
        reg = register(r.render(initial_state(scene)), runs[0].image)
        raw = movements_from_runs(runs, scene, r, calibrate=False)
        moves = movements_from_runs(runs, scene, r)
    assert (reg.dx, reg.dy) == pytest.approx((4.0, 3.0), abs=0.3)
    assert reg.gain[0] == pytest.approx(1 / 0.9, abs=0.06)
    assert [(m.part, m.target) for m in moves] == steps
    assert min(m.confidence for m in moves) > 0.7
    raw_ok = [(m.part, m.target) for m in raw] == steps
    assert not raw_ok or min(m.confidence for m in raw) < min(m.confidence for m in moves)  # calibration matters
