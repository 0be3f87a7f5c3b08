"""Narrations for demonstration videos: shared YAML+WAV loading, step checks, piper synthesis."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from demo.audio import (
    check_steps,
    default_sentences,
    load_narration,
    parse_steps,
    speech_bounds,
    split_sentences,
    synthesize_narration,
)
from demo.values import DemoError
from schemas.task import Subtask
from specs import load_scene

NARRATIONS = Path(__file__).resolve().parents[2].parent / "shared" / "narrations"
needs_shared = pytest.mark.skipif(not (NARRATIONS / "demo_01.yaml").exists(), reason="../shared/narrations missing")


@pytest.fixture(scope="module")
def scene():
    return load_scene()


def test_parse_steps_reads_semicolon_separated_triples() -> None:
    steps = parse_steps("insert gear1 shaft1;  engage gear2 compound_gear ;")
    assert steps == (
        Subtask(skill="insert", part="gear1", target="shaft1"),
        Subtask(skill="engage", part="gear2", target="compound_gear"),
    )
    with pytest.raises(DemoError, match="'insert gear1'"):
        parse_steps("insert gear1")
    with pytest.raises(DemoError, match="no steps"):
        parse_steps(" ; ")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("insert gear9 shaft1", r"unknown part 'gear9'; valid: \['gear1', 'compound_gear'"),
        ("twist gear1 shaft1", r"unknown skill 'twist'; valid: \['insert', 'engage', 'place'\]"),
        ("insert gear1 shaft3", r"cannot be inserted onto 'shaft3'; valid targets: \['shaft1'\]"),
        ("insert gear1 shaft1; insert gear1 shaft1", r"moved twice.*gear1"),
        (
            "engage gear2 compound_gear; insert compound_gear shaft2",
            r"step 0 \(engage gear2 compound_gear\) puts gear2 on compound_gear, which step 1 .* moves afterwards",
        ),
    ],
)
def test_check_steps_names_the_bad_value_and_the_valid_ones(scene, text: str, message: str) -> None:
    with pytest.raises(DemoError, match=message):
        check_steps(parse_steps(text), scene)


@needs_shared
def test_load_shared_narration_has_steps_sentences_and_audio(scene) -> None:
    n = load_narration(NARRATIONS / "demo_08.yaml", scene)
    assert n.language == "de" and n.sample_rate == 16000
    assert [s.part for s in n.steps] == ["gear1", "compound_gear", "gear2", "gear3", "cover_plate"]
    assert n.duration_s == pytest.approx(24.46, abs=0.05)
    first = n.sentences[0]
    lo, hi = int(first.start_s * n.sample_rate), int(first.end_s * n.sample_rate)
    assert np.abs(n.audio[lo:hi]).max() > 0.1  # speech where the YAML says
    assert np.abs(n.audio[: int(0.3 * n.sample_rate)]).max() < 0.05  # silence before it


@needs_shared
def test_bad_narrations_raise_demo_errors(scene, tmp_path: Path) -> None:
    with pytest.raises(DemoError, match="not found"):
        load_narration(tmp_path / "nope.yaml", scene)
    shutil.copy(NARRATIONS / "demo_01.yaml", tmp_path / "lonely.yaml")
    with pytest.raises(DemoError, match=r"lonely\.wav' not found"):
        load_narration(tmp_path / "lonely.yaml", scene)
    shutil.copy(NARRATIONS / "demo_01.wav", tmp_path / "bad.wav")
    (tmp_path / "bad.yaml").write_text(
        (NARRATIONS / "demo_01.yaml").read_text().replace("part: gear3", "part: gear7"), encoding="utf-8"
    )
    with pytest.raises(DemoError, match="unknown part 'gear7'"):
        load_narration(tmp_path / "bad.yaml", scene)
    (tmp_path / "bad.yaml").write_text("id: x\nlanguage: en\nsteps: [\n", encoding="utf-8")
    with pytest.raises(DemoError, match="not valid YAML"):
        load_narration(tmp_path / "bad.yaml", scene)
    (tmp_path / "bad.yaml").write_text("id: x\nlanguage: fr\nsteps: []\nsentences: []\n", encoding="utf-8")
    with pytest.raises(DemoError, match="language"):
        load_narration(tmp_path / "bad.yaml", scene)


def test_default_sentences_and_split(scene) -> None:
    steps = parse_steps("insert gear1 shaft1; place cover_plate base_plate")
    assert default_sentences(steps, scene) == (
        "First, insert the large gear onto the left shaft.",
        "Finally, place the cover plate on the base plate.",
    )
    assert split_sentences("Put it on. Then the next one!  Done?") == ("Put it on.", "Then the next one!", "Done?")


def test_speech_bounds_finds_the_loud_part() -> None:
    rate = 1000
    audio = np.zeros(3000, np.float32)
    audio[1200:2100] = 0.5
    lo, hi = speech_bounds(audio, rate)
    assert abs(lo - 1200) <= 10 and abs(hi - 2100) <= 10


def test_piper_synthesis_measures_sentence_timings(scene) -> None:
    steps = parse_steps("insert gear3 shaft3; place cover_plate base_plate")
    n = synthesize_narration(steps, ("Insert the small gear.", "Now place the cover."), scene)
    assert n.language == "en" and n.sample_rate == 22050 and "piper" in n.tts_engine
    assert [s.step for s in n.sentences] == [0, 1]
    a, b = n.sentences
    assert a.start_s == pytest.approx(0.5, abs=0.01) and a.end_s < b.start_s - 0.9
    assert n.duration_s == pytest.approx(b.end_s + 0.5, abs=0.02)
    rate = n.sample_rate
    for s in n.sentences:  # loud inside each sentence, silent in the gap between them
        assert np.sqrt(np.mean(n.audio[int(s.start_s * rate) : int(s.end_s * rate)] ** 2)) > 0.05
    assert np.abs(n.audio[int((a.end_s + 0.05) * rate) : int((b.start_s - 0.05) * rate)]).max() == 0.0
    with pytest.raises(DemoError, match=r"1 sentence\(s\).*2 step\(s\)"):
        synthesize_narration(steps, ("Only one.",), scene)
