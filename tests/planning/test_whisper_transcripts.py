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
