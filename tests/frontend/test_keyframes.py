"""Key frames on a synthetic video with known change points, a flash, a passing hand and sensor noise."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from frontend.errors import KeyFrameSpecError
from frontend.keyframes import (
    KeyFrameOptions,
    load_sidecar,
    parse_at,
    select_keyframes,
    sidecar_path,
    write_keyframes,
)
from frontend.media_writer import write_video
from schemas.media import Segment, Transcript

FPS, W, H = 25, 320, 240
SLIDE_S = 0.6
# (start of the move, from, to): each part slides to its new place, then the scene is still
MOVES = [
    (1.5, (20, 30), (150, 40)),
    (4.0, (40, 150), (200, 170)),
    (6.5, (120, 100), (120, 10)),
    (9.5, (250, 40), (30, 180)),
    (12.0, (200, 120), (260, 190)),
    (14.5, (90, 60), (10, 100)),
    (17.0, (270, 150), (180, 80)),
    (19.5, (150, 200), (60, 20)),
]
FLASHES = [(8.2, 8.32), (16.0, 16.08)]
HAND = (11.0, 11.6)  # enters and leaves: the scene is the same afterwards
DURATION = 22.0
EXPECTED = [0.0] + [start + SLIDE_S for start, _, _ in MOVES]
TOLERANCE_S = 0.35


def scene_frame(t: float, noise: np.ndarray, background: np.ndarray) -> np.ndarray:
    img = background.copy()
    for k, (start, a, b) in enumerate(MOVES):
        u = float(np.clip((t - start) / SLIDE_S, 0, 1))
        x, y = int(a[0] + (b[0] - a[0]) * u), int(a[1] + (b[1] - a[1]) * u)
        img[y : y + 28, x : x + 36] = (200 - 18 * k, 70 + 20 * k, 120 + 10 * k)
    if HAND[0] <= t < HAND[1]:
        x = int(-70 + (t - HAND[0]) / (HAND[1] - HAND[0]) * (W + 70))
        img[140:230, max(0, x) : max(0, x + 70)] = (225, 185, 165)
    if any(a <= t < b for a, b in FLASHES):
        img = img * 1.7 + 50
    img = img + noise[int(t * FPS) % len(noise)]
    return np.clip(img, 0, 255).astype(np.uint8)


@pytest.fixture(scope="module")
def video(tmp_path_factory: pytest.TempPathFactory) -> Path:
    rng = np.random.default_rng(11)
    background = rng.integers(40, 100, (H // 8, W // 8, 1)).repeat(8, 0).repeat(8, 1).repeat(3, 2).astype(np.float32)
    path = tmp_path_factory.mktemp("kf") / "demo.mp4"
    noise = rng.normal(0, 5, (7, H, W, 3)).astype(np.float32)
    frames = (scene_frame(i / FPS, noise, background) for i in range(int(DURATION * FPS)))
    return write_video(path, frames, fps=FPS)


@pytest.fixture(scope="module")
def auto_keys(video: Path):
    return select_keyframes(video)


def test_precision_and_recall_on_known_change_points(auto_keys):
    times = [k.time_s for k in auto_keys]
    assert all(k.source == "auto" for k in auto_keys)
    matched = {i for i, e in enumerate(EXPECTED) if any(abs(t - e) <= TOLERANCE_S for t in times)}
    true_pos = [t for t in times if any(abs(t - e) <= TOLERANCE_S for e in EXPECTED)]
    recall = len(matched) / len(EXPECTED)
    precision = len(true_pos) / len(times)
    assert recall >= 0.9 and precision >= 0.9, (times, EXPECTED)


def test_flash_and_passing_hand_are_not_changes(auto_keys):
    for a, b in [*FLASHES, HAND]:
        assert not [k.time_s for k in auto_keys if a - 0.1 <= k.time_s <= b + 0.5]


def test_key_frames_carry_the_settled_picture(auto_keys):
    after_first_move = next(k for k in auto_keys if abs(k.time_s - EXPECTED[1]) <= TOLERANCE_S)
    image = cv2.imdecode(np.frombuffer(after_first_move.png, np.uint8), cv2.IMREAD_COLOR)
    assert image.shape == (H, W, 3)
    x, y = MOVES[0][2]
    patch = image[y + 4 : y + 24, x + 4 : x + 32]  # BGR: the part's red channel is high, blue lower
    assert patch[..., 2].mean() > 170 and abs(patch[..., 0].mean() - 120) < 30


def test_narration_frames_merge_with_auto_frames(video: Path, auto_keys):
    transcript = Transcript(
        language="en",
        segments=(
            Segment(start=0.5, end=2.0, text="First the large gear."),  # 0.1 s from the auto frame at 2.1 s
            Segment(start=8.4, end=8.9, text="Let me check."),  # nothing moves at 8.9 s
        ),
    )
    keys = select_keyframes(video, transcript=transcript, options=KeyFrameOptions(images=False))
    narration = [k for k in keys if k.source == "narration"]
    assert [round(k.time_s, 1) for k in narration] == [8.9]
    assert len(keys) == len(auto_keys) + 1
    assert [k.time_s for k in keys] == sorted(k.time_s for k in keys)
    assert all(k.png is None for k in keys)


def test_manual_override_by_option_and_sidecar(video: Path, tmp_path: Path):
    keys = select_keyframes(video, manual=parse_at("3.0,0:07.6"))
    assert [(k.source, k.time_s, k.index) for k in keys] == [("manual", 3.0, 75), ("manual", 7.6, 190)]
    sidecar = video.with_suffix(".keyframes.yaml")
    sidecar.write_text("keyframes: [2.2, '0:05']\n")
    try:
        assert sidecar_path(video) == sidecar
        assert load_sidecar(sidecar) == [2.2, 5.0]
    finally:
        sidecar.unlink()
    assert sidecar_path(video) is None


@pytest.mark.parametrize("text", ["abc", "1,,x", "-2", ""])
def test_bad_manual_times_are_refused(text: str):
    with pytest.raises(KeyFrameSpecError):
        parse_at(text)


def test_manual_time_after_the_end_is_refused(video: Path):
    with pytest.raises(KeyFrameSpecError, match="after the video's end"):
        select_keyframes(video, manual=[1.0, 99.0])


def test_bad_sidecar_is_refused(tmp_path: Path):
    bad = tmp_path / "x.keyframes.yaml"
    bad.write_text("times: [1, 2]\n")
    with pytest.raises(KeyFrameSpecError, match="unknown keys"):
        load_sidecar(bad)


def test_write_keyframes_writes_all_files_or_none(auto_keys, tmp_path: Path):
    out = tmp_path / "frames"
    files = write_keyframes(auto_keys, out)
    assert [f.name for f in sorted(out.glob("*.png"))] == sorted(f.name for f in files)
    index = json.loads((out / "keyframes.json").read_text())["keyframes"]
    assert [row["time_s"] for row in index] == [k.time_s for k in auto_keys]
    imageless = [auto_keys[0].model_copy(update={"png": None})]
    with pytest.raises(KeyFrameSpecError):
        write_keyframes(imageless, tmp_path / "other")
    assert not (tmp_path / "other").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["frames"]


def test_cli_keyframes_manual_to_folder_and_auto_as_json(
    video: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    from cli.main import main

    out = tmp_path / "kf"
    assert main(["keyframes", str(video), "--at", "3,0:07.6", "--out", str(out), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["keyframes"]
    assert [(r["source"], r["time_s"]) for r in rows] == [("manual", 3.0), ("manual", 7.6)]
    assert all(Path(r["file"]).is_file() and Path(r["file"]).parent == out for r in rows)
    assert main(["keyframes", str(video), "--json"]) == 0  # the video has no audio: automatic frames only
    rows = json.loads(capsys.readouterr().out)["keyframes"]
    assert {r["source"] for r in rows} == {"auto"} and len(rows) == len(EXPECTED)
    assert main(["keyframes", str(video), "--at", "5,120"]) == KeyFrameSpecError.exit_code
    assert "after the video's end" in capsys.readouterr().err


def test_a_change_just_before_the_end_still_gives_a_key_frame(tmp_path: Path):
    base = np.full((96, 128, 3), 70, np.uint8)
    moved = base.copy()
    moved[20:60, 30:80] = 220
    frames = [base] * 25 + [moved] * 5  # 1.0 s still, then 0.2 s of the new state: shorter than settle_s
    keys = select_keyframes(write_video(tmp_path / "short.mp4", frames, fps=25), options=KeyFrameOptions(images=False))
    assert [(k.source, k.index) for k in keys] == [("auto", 0), ("auto", 25)]


SHARED = Path(__file__).resolve().parents[3] / "shared"


@pytest.mark.skipif(not (SHARED / "narrations").is_dir(), reason="shared narrations not found")
@pytest.mark.parametrize("name", ["demo_04", "demo_12"])
def test_rendered_hand_demonstration_gives_one_key_frame_per_step(name: str, tmp_path: Path, monkeypatch):
    """The project's own demonstration renderer: each step's key frame falls after its part settled."""
    monkeypatch.setenv("MUJOCO_GL", "egl")
    from demo.audio import load_narration
    from demo.render import DemoOptions, render_demo
    from specs import load_scene

    scene = load_scene()
    narration = load_narration(SHARED / "narrations" / f"{name}.yaml", scene)
    video = tmp_path / f"{name}.mp4"
    truth = render_demo(narration, video, scene=scene, options=DemoOptions(fps=12, width=320, height=240))
    keys = [k.time_s for k in select_keyframes(video, options=KeyFrameOptions(images=False))]
    assert keys[0] == 0.0
    timings = truth.step_timings
    windows = [
        (s.settled_s - 0.3, timings[i + 1].start_s + 0.3 if i + 1 < len(timings) else truth.duration_s)
        for i, s in enumerate(timings)
    ]
    assert all(any(a <= k <= b for k in keys) for a, b in windows), (keys, windows)
    assert sum(any(a <= k <= b for a, b in windows) for k in keys[1:]) / len(keys[1:]) >= 0.9
