"""Real Whisper base on the shared narrations (transcribed once per session), the model checks, and the CLI."""

from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from cli.main import main
from frontend.chinese import to_simplified
from frontend.errors import (
    ModelError,
    NoAudioError,
    NotMediaError,
    SilentAudioError,
    UnsupportedLanguageError,
)
from frontend.media import decode_audio
from frontend.media_writer import write_video
from frontend.text_metrics import error_rate
from frontend.transcribe import (
    TranscribeOptions,
    check_language,
    detect_language,
    transcribe_audio,
    vocabulary_prompt,
)
from frontend.whisper_model import UPSTREAM_SHA256, default_model_dir, load_model, resolve_model_dir, verify
from schemas.media import Transcript
from specs import load_scene

ROOT = Path(__file__).resolve().parents[2]
SHARED = Path(os.environ["VIDEO2BT_SHARED"]) if os.environ.get("VIDEO2BT_SHARED") else ROOT.parent / "shared"
NARRATIONS = SHARED / "narrations"
needs_narrations = pytest.mark.skipif(not NARRATIONS.is_dir(), reason=f"shared narrations not found at {NARRATIONS}")
MAX_ERROR = {"en": 0.05, "de": 0.08, "zh": 0.20}


@pytest.fixture(scope="session")
def narrated() -> list[tuple[dict, Transcript]]:
    """Every shared narration with its ground truth and its (primed, detected-language) transcript."""
    out = []
    for spec in sorted(NARRATIONS.glob("*.yaml")):
        truth = yaml.safe_load(spec.read_text(encoding="utf-8"))
        out.append((truth, transcribe_audio(decode_audio(spec.with_suffix(".wav")))))
    return out


@needs_narrations
@pytest.mark.slow
def test_accuracy_per_language_meets_the_targets(narrated):
    errors: dict[str, list[float]] = {}
    for truth, transcript in narrated:
        reference = " ".join(s["text"] for s in truth["sentences"])
        errors.setdefault(truth["language"], []).append(error_rate(reference, transcript.text, truth["language"]))
    assert set(errors) == {"en", "de", "zh"}
    means = {lang: sum(v) / len(v) for lang, v in errors.items()}
    assert all(means[lang] <= MAX_ERROR[lang] for lang in means), means


@needs_narrations
@pytest.mark.slow
def test_language_is_detected_on_every_narration(narrated):
    assert [t.language for _, t in narrated] == [truth["language"] for truth, _ in narrated]


@needs_narrations
@pytest.mark.slow
def test_segment_starts_match_sentence_starts(narrated):
    hits = total = 0
    for truth, transcript in narrated:
        starts = [s.start for s in transcript.segments]
        assert starts == sorted(starts) and all(s.end > s.start for s in transcript.segments)
        for sentence in truth["sentences"]:
            total += 1
            hits += any(abs(t - sentence["start_s"]) <= 0.7 for t in starts)
    assert hits / total >= 0.9, (hits, total)


@needs_narrations
@pytest.mark.slow
def test_chinese_is_written_in_simplified_characters(narrated):
    chinese = [t.text for truth, t in narrated if truth["language"] == "zh"]
    assert chinese and all(text == to_simplified(text) and "," not in text for text in chinese)
    assert any("齿轮" in text for text in chinese)  # primed: 齿轮, not 尺轮 / 翅轮


def test_vocabulary_prompt_uses_only_scene_names():
    scene = load_scene()
    prompt = vocabulary_prompt(scene, "de")
    assert "Doppelzahnrad" in prompt and "linke Welle" in prompt
    assert "Parallelgreifer" not in prompt  # tools are not narrated parts
    assert "左边的轴" in vocabulary_prompt(scene, "zh")
    with pytest.raises(UnsupportedLanguageError, match=r"'fr'.*\['en', 'de', 'zh'\]"):
        vocabulary_prompt(scene, "fr")  # type: ignore[arg-type]


def _names(scene_name: str, language: str) -> set[str]:
    """The words (en, de) or the names (zh) of a scene's parts and fixed objects."""
    scene = load_scene(scene_name)
    names = {a for o in scene.objects if o.kind in ("part", "fixed") for a in o.aliases.get(language, ())}
    if language == "zh":
        return names
    return {w.lower() for a in names for w in re.findall(r"\w+", a)}


def _heard(prompt: str, language: str) -> set[str]:
    return {prompt} if language == "zh" else {w.lower() for w in re.findall(r"\w+", prompt)}


@pytest.mark.parametrize("language", ["en", "de", "zh"])
@pytest.mark.parametrize(("own", "other"), [("cranfield", "gearset"), ("gearset", "cranfield")])
def test_each_assembly_primes_whisper_with_its_own_names_and_none_of_the_other(own: str, other: str, language: str):
    """Issue 28: the prompt holds every name the scene gives its parts and fixed objects, and no word that only
    the other assembly uses (no "gear" in the Cranfield prompt, no "pendulum" in the gearset's)."""
    scene = load_scene(own)
    prompt = vocabulary_prompt(scene, language)  # type: ignore[arg-type]
    for obj in scene.objects:
        if obj.kind in ("part", "fixed"):
            assert all(alias in prompt for alias in obj.aliases.get(language, ())), (obj.id, prompt)
    foreign = _names(other, language) - _names(own, language)
    if language == "zh":  # a name of the other's that is part of one of its own (轴 in 左边的轴) is its own too
        foreign = {n for n in foreign if not any(n in mine for mine in _names(own, language))}
        assert not [n for n in foreign if n in prompt], prompt
    else:
        assert not _heard(prompt, language) & foreign, prompt


def test_unsupported_languages_are_refused():
    assert check_language("zh") == "zh"
    with pytest.raises(UnsupportedLanguageError, match=r"'fr'.*\['en', 'de', 'zh'\]"):
        check_language("fr")

    class FrenchSounding:  # stands in for Whisper's language head: the mapping to an error is what is tested
        def detect_language(self, audio):
            return "fr", 0.93, [("fr", 0.93)]

    with pytest.raises(UnsupportedLanguageError, match="sounds like 'fr'"):
        detect_language(FrenchSounding(), np.zeros(16000, np.float32))


def test_silence_is_refused_before_the_model_runs():
    with pytest.raises(SilentAudioError, match="silent"):
        transcribe_audio(np.zeros(3 * 16000, np.float32))
    hiss = np.random.default_rng(0).normal(0, 3e-4, 3 * 16000).astype(np.float32)  # about -70 dBFS
    with pytest.raises(SilentAudioError):
        transcribe_audio(hiss)


def test_model_is_verified_and_loaded_once(tmp_path: Path):
    base = resolve_model_dir()
    assert base == default_model_dir()
    verify(base)
    assert load_model() is load_model(base)
    tampered = tmp_path / "tampered"
    tampered.mkdir()
    for name in UPSTREAM_SHA256:
        (tampered / name).symlink_to(base / name)
    (tampered / "config.json").unlink()
    config = json.loads((base / "config.json").read_text())
    (tampered / "config.json").write_text(json.dumps({**config, "suppress_ids": []}))
    with pytest.raises(ModelError, match=r"config\.json.*does not match upstream"):
        verify(tampered)
    with pytest.raises(ModelError, match="not a CTranslate2 Whisper model folder"):
        resolve_model_dir(tmp_path / "nowhere")


@needs_narrations
def test_a_user_model_folder_is_loaded_as_given(tmp_path: Path):
    copy = tmp_path / "my-model"
    shutil.copytree(default_model_dir(), copy, copy_function=os.link)
    audio = decode_audio(NARRATIONS / "demo_14.wav")
    seen: list[tuple[float, float]] = []
    transcript = transcribe_audio(
        audio, TranscribeOptions(language="zh", model_dir=copy), progress=lambda d, t: seen.append((d, t))
    )
    assert transcript.model == "my-model" and transcript.language == "zh"
    assert seen and seen[-1][0] == seen[-1][1] == pytest.approx(len(audio) / 16000)


@needs_narrations
def test_cli_transcribes_a_video_as_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    audio = decode_audio(NARRATIONS / "demo_04.wav")
    frames = (np.full((64, 64, 3), 90, np.uint8) for _ in range(int(len(audio) / 16000 * 10)))
    video = write_video(tmp_path / "terse.mp4", frames, fps=10, audio=audio)
    assert main(["transcribe", str(video), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert list(out) == ["language", "text", "segments"] and out["language"] == "en"
    assert all(list(s) == ["start", "end", "text"] for s in out["segments"])
    assert len(out["segments"]) == 5 and "shaft" in out["text"].lower() and "chaff" not in out["text"].lower()
    assert out["text"] == " ".join(s["text"] for s in out["segments"])


def test_cli_errors_have_their_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    notes = tmp_path / "notes.wav"
    notes.write_text("not audio\n" * 50)
    assert main(["transcribe", str(notes)]) == NotMediaError.exit_code
    assert main(["transcribe", str(notes), "--language", "fr"]) == UnsupportedLanguageError.exit_code
    from frontend.media_writer import write_audio

    quiet = write_audio(tmp_path / "quiet.flac", np.zeros(2 * 16000, np.float32))
    assert main(["transcribe", str(quiet), "--json"]) == SilentAudioError.exit_code
    mute = write_video(tmp_path / "mute.mp4", [np.zeros((32, 32, 3), np.uint8)] * 5, fps=5)
    assert main(["transcribe", str(mute)]) == NoAudioError.exit_code
    captured = capsys.readouterr()
    assert captured.out == ""  # nothing half-done is printed
    err = captured.err
    assert err.count("video2bt: error: ") == 4 and "not an audio or video file" in err and "'fr'" in err
    assert "silent" in err and "no audio stream" in err


def test_long_inputs_report_progress_on_stderr(capsys: pytest.CaptureFixture[str]):
    from frontend.transcribe import stderr_progress

    report = stderr_progress("transcribe", min_total_s=60)
    report(5.0, 30.0)  # short input: quiet
    for done in (12.0, 13.0, 60.0, 120.0):
        report(done, 120.0)
    err = capsys.readouterr().err
    assert "5.0/30.0" not in err
    assert err.splitlines() == [
        "transcribe: 12.0/120.0 s (10 %)",
        "transcribe: 60.0/120.0 s (50 %)",
        "transcribe: 120.0/120.0 s (100 %)",
    ]


def test_error_rates_normalise_case_numbers_hyphens_and_script():
    assert error_rate("Zahnrad eins auf Welle eins.", "zahnrad 1 auf Welle eins", "de") == 0.0
    assert error_rate("Stecke das Doppelzahnrad", "Stecke das Doppel-Zahnrad", "de") == 0.0
    assert error_rate("Large gear, shaft one.", "large gear chaff 1", "en") == 0.25
    assert error_rate("把大齿轮插到左边的轴上。", "把大齒輪插到左邊的周上", "zh") == pytest.approx(1 / 11)


def test_glued_function_words_are_split_only_before_scene_words():
    from frontend.glued_words import scene_words, split_glued
    from frontend.transcribe import vocabulary

    known = scene_words(vocabulary(load_scene(), "de"))
    text = "Doppelzahnrad aufwelle zwei, Auflage und Aufwellen."
    assert split_glued(text, known, "de") == "Doppelzahnrad auf Welle zwei, Auflage und Aufwellen."
