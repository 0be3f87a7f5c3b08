"""Offline Stage A on the shared narrations (ground-truth sentence text) and on held-out paraphrases."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from planning.errors import PlanningError
from planning.evaluate import simulated_feedback, tda
from planning.interpret import interpret_offline, transcript_of
from planning.refine import refine_offline
from schemas import Domain, Scene, Subtask
from schemas.evidence import Movement, VisualEvidence
from tests.planning.paraphrases import CASES

NARRATIONS = Path(__file__).resolve().parents[2].parent / "shared" / "narrations"


def _items() -> list[dict]:
    if not NARRATIONS.is_dir():
        return []
    return [yaml.safe_load(p.read_text()) for p in sorted(NARRATIONS.glob("demo_*.yaml"))]


def _plan(sentences: list[str], language: str, scene: Scene, domain: Domain) -> list[tuple[str, str, str]]:
    plan = interpret_offline(transcript_of(sentences, language), scene, domain)  # type: ignore[arg-type]
    return [(s.skill, s.part, s.target) for s in plan.subtasks]


@pytest.mark.skipif(not NARRATIONS.is_dir(), reason="../shared/narrations is missing")
def test_shared_narrations_meet_the_targets_per_language(scene: Scene, domain: Domain) -> None:
    scores: dict[str, list[float]] = {}
    refined: dict[str, list[float]] = {}
    for item in _items():
        truth = [Subtask(**s) for s in item["steps"]]
        transcript = transcript_of([s["text"] for s in item["sentences"]], item["language"])
        plan = interpret_offline(transcript, scene, domain)
        scores.setdefault(item["language"], []).append(tda(plan, truth))
        feedback = simulated_feedback(plan, truth, item["language"], scene, domain)
        after = refine_offline(plan, feedback, item["language"], scene, domain) if feedback else plan
        refined.setdefault(item["language"], []).append(tda(after, truth))
    assert set(scores) == {"en", "de", "zh"}
    for language, values in scores.items():
        assert sum(values) / len(values) >= 0.95, (language, values)
        assert refined[language] == [1.0] * len(refined[language]), language


@pytest.mark.parametrize(("language", "sentences", "expected"), CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_held_out_paraphrases(
    language: str, sentences: list[str], expected: list, scene: Scene, domain: Domain
) -> None:
    assert _plan(sentences, language, scene, domain) == expected


def test_constraints_c_come_from_the_scene_for_the_used_objects(scene: Scene, domain: Domain) -> None:
    plan = interpret_offline(transcript_of(["Insert the small gear onto the right shaft."], "en"), scene, domain)
    facts = {str(c) for c in plan.constraints}
    assert "can_insert_to(gear3, shaft3)" in facts
    assert "can_manipulate(parallel_gripper, gear3)" in facts
    assert not any("gear1" in f for f in facts)
    assert plan.source == "offline" and plan.language == "en"


def test_visual_evidence_fills_a_vague_narration(scene: Scene, domain: Domain) -> None:
    transcript = transcript_of(["Now I put this one over there."], "en")
    seen = VisualEvidence(movements=(Movement(start_s=0.6, end_s=2.8, part="gear3", target="shaft3"),))
    plan = interpret_offline(transcript, scene, domain, evidence=seen)
    assert [str(s) for s in plan.subtasks] == ["insert gear3 shaft3"]


def test_evidence_does_not_override_clear_words(scene: Scene, domain: Domain) -> None:
    transcript = transcript_of(["Insert the large gear onto the left shaft."], "en")
    seen = VisualEvidence(movements=(Movement(start_s=0.6, end_s=2.8, part="gear3", target="shaft3", confidence=0.3),))
    assert [str(s) for s in interpret_offline(transcript, scene, domain, evidence=seen).subtasks] == [
        "insert gear1 shaft1"
    ]


def test_talk_without_steps_is_an_error_naming_the_parts(scene: Scene, domain: Domain) -> None:
    with pytest.raises(PlanningError, match="gear1"):
        interpret_offline(transcript_of(["Hello there.", "Let me check the alignment."], "en"), scene, domain)


def test_whisper_style_transcript_with_merged_sentences(scene: Scene, domain: Domain) -> None:
    # Whisper joins short sentences with commas and drops a word ("small")
    text = "Large gear, shaft 1, gear, shaft 3, double gear, shaft 2, medium gear, onto the double gear, Done."
    assert _plan([text], "en", scene, domain) == [
        ("insert", "gear1", "shaft1"),
        ("insert", "gear3", "shaft3"),
        ("insert", "compound_gear", "shaft2"),
        ("engage", "gear2", "compound_gear"),
    ]
