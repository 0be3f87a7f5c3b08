"""Offline Stage A from real Whisper transcripts of the shared narrations (unprimed: more recognition errors)."""

from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest
import yaml

from planning.evaluate import tda
from planning.interpret import interpret_offline
from schemas import Domain, Scene, Subtask

NARRATIONS = Path(__file__).resolve().parents[2].parent / "shared" / "narrations"
ITEMS = ["demo_04", "demo_11", "demo_13", "demo_15"]  # terse en, ids-spoken de, self-correcting zh, unpunctuated zh


@pytest.mark.slow
@pytest.mark.skipif(not NARRATIONS.is_dir(), reason="../shared/narrations is missing")
@pytest.mark.parametrize("item", ITEMS)
def test_whisper_transcripts_plan_exactly(item: str, scene: Scene, domain: Domain) -> None:
    from frontend.transcribe import TranscribeOptions, transcribe_audio

    truth = yaml.safe_load((NARRATIONS / f"{item}.yaml").read_text())
    with wave.open(str(NARRATIONS / f"{item}.wav")) as w:
        audio = np.frombuffer(w.readframes(w.getnframes()), dtype=np.int16).astype(np.float32) / 32768
    transcript = transcribe_audio(audio, TranscribeOptions(language=truth["language"], prime=False), scene=scene)
    plan = interpret_offline(transcript, scene, domain)
    assert tda(plan, [Subtask(**s) for s in truth["steps"]]) == 1.0, transcript.text


@pytest.mark.slow
@pytest.mark.skipif(not NARRATIONS.is_dir(), reason="../shared/narrations is missing")
@pytest.mark.parametrize("prime", [False, True], ids=["unprimed", "primed"])
def test_every_shared_narration_from_whisper_meets_the_targets_per_language(
    prime: bool, scene: Scene, domain: Domain
) -> None:
    """All 15 narrations through Whisper (which writes some Chinese pauses as bare spaces): TDA >= 0.95 per
    language, every plan feasible."""
    from frontend.transcribe import TranscribeOptions, transcribe_audio
    from planning.evaluate import check_rates

    by_language: dict[str, list[float]] = {}
    for path in sorted(NARRATIONS.glob("demo_*.yaml")):
        truth = yaml.safe_load(path.read_text())
        with wave.open(str(path.with_suffix(".wav"))) as w:
            audio = np.frombuffer(w.readframes(w.getnframes()), dtype=np.int16).astype(np.float32) / 32768
        options = TranscribeOptions(language=truth["language"], prime=prime)
        plan = interpret_offline(transcribe_audio(audio, options, scene=scene), scene, domain)
        rates = check_rates(plan, scene, domain)
        assert rates.lcr == rates.svr == 1.0, truth["id"]
        by_language.setdefault(truth["language"], []).append(tda(plan, [Subtask(**s) for s in truth["steps"]]))
    assert set(by_language) == {"en", "de", "zh"}
    for language, values in by_language.items():
        assert sum(values) / len(values) >= 0.95, (language, values)
