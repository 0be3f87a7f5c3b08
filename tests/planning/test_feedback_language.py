"""Review feedback is read in its own language (en/de/zh), whatever the video's; what cannot be applied says
what was not understood. Phrasings here are not the refiner's own examples."""

from __future__ import annotations

import pytest

from planning.errors import PlanningError
from planning.feedback import FeedbackNotUnderstood, detect_language, examples
from planning.refine import refine_offline, unapplied
from planning.vocabulary import Vocabulary
from schemas import Domain, Language, PipelineSpec, Scene, Subtask, TaskPlan

GEAR1 = Subtask(skill="insert", part="gear1", target="shaft1")
GEAR3 = Subtask(skill="insert", part="gear3", target="shaft3")
COVER = Subtask(skill="place", part="cover_plate", target="base_plate")


def _plan(language: Language, *steps: Subtask) -> TaskPlan:
    return TaskPlan(subtasks=steps, language=language)


@pytest.mark.parametrize(
    ("text", "language"),
    [
        ("please swap steps one and two", "en"),
        ("get rid of the second step", "en"),
        ("the last step is wrong, remove it", "en"),
        ("step two goes onto the middle shaft", "en"),
        ("bitte Schritt 2 löschen", "de"),
        ("der zweite Schritt ist falsch", "de"),
        ("vertausche die Schritte eins und zwei", "de"),
        ("Schritt 2 soll auf die mittlere Welle", "de"),
        ("删除第二步", "zh"),
        ("第一步不对", "zh"),
        ("把最后一步去掉", "zh"),
    ],
)
@pytest.mark.parametrize("video_language", ["en", "de", "zh"])
def test_the_feedback_language_is_its_own_whatever_the_video(
    text: str, language: Language, video_language: Language, vocab: Vocabulary
) -> None:
    assert detect_language(text, vocab, video_language) == language


@pytest.mark.parametrize(
    ("video", "feedback", "expected"),
    [
        ("de", "swap the first two steps", [GEAR3, GEAR1]),
        ("de", "The second step is the small gear onto the right shaft.", [GEAR1, GEAR3]),
        ("de", "please get rid of the last step", [GEAR1]),
        ("en", "Schritt 2 ist das kleine Zahnrad auf der rechten Welle", [GEAR1, GEAR3]),
        ("en", "kannst du Schritt eins und zwei vertauschen?", [GEAR3, GEAR1]),
        ("de", "把最后一步去掉", [GEAR1]),
        ("zh", "drop step 2", [GEAR1]),
    ],
)
def test_feedback_in_another_language_than_the_video_is_applied(
    video: Language, feedback: str, expected: list[Subtask], scene: Scene, domain: Domain
) -> None:
    first = [GEAR1, GEAR3] if "swap" in feedback or "vertauschen" in feedback else [GEAR1, COVER]
    refined = refine_offline(_plan(video, *first), feedback, None, scene, domain)
    assert list(refined.subtasks) == expected
    assert refined.language == video  # the plan stays the video's; only the feedback was read in its language


@pytest.mark.parametrize("language", ["en", "de", "zh"])
def test_every_example_shown_to_a_reviewer_is_understood(language: Language, scene: Scene, domain: Domain) -> None:
    plan = _plan("de", GEAR1, GEAR3)  # room for each example's edit (the cover plate can still be added)
    for example in examples(scene, domain)[language]:
        refine_offline(plan, example, None, scene, domain)  # raises if an example we show cannot be applied


def test_unintelligible_feedback_names_what_was_not_understood_with_examples(scene: Scene, domain: Domain) -> None:
    with pytest.raises(FeedbackNotUnderstood, match="cannot apply") as caught:
        refine_offline(_plan("de", GEAR1, COVER), "zorp blifft wumble", None, scene, domain)
    assert isinstance(caught.value, PlanningError)  # the flow asks again; other callers see a planning error
    message = str(caught.value)
    assert "zorp" in message and "wumble" in message
    assert "tausche Schritt 1 und 2" in message and "swap steps 1 and 2" in message  # a guess: several languages


def test_what_was_not_understood_of_applied_feedback_is_named(scene: Scene, domain: Domain) -> None:
    plan = _plan("de", GEAR1, GEAR3)
    feedback = "Swap steps 1 and 2. Also, zorp the wumble please!"
    assert list(refine_offline(plan, feedback, None, scene, domain).subtasks) == [GEAR3, GEAR1]
    assert unapplied(plan, feedback, scene, domain) == ["also, zorp the wumble please"]
    assert unapplied(plan, "swap steps 1 and 2", scene, domain) == []


def test_an_explicit_language_is_kept_as_the_planning_study_measures_it(scene: Scene, domain: Domain) -> None:
    # eval planning passes the narration's language: its one round is measured exactly as before
    plan = _plan("de", GEAR1, GEAR3)
    assert list(refine_offline(plan, "tausche Schritt 1 und 2", "de", scene, domain).subtasks) == [GEAR3, GEAR1]
    with pytest.raises(PlanningError, match="cannot apply"):
        refine_offline(plan, "swap steps 1 and 2", "de", scene, domain)


def test_review_rounds_are_part_of_the_pipeline_spec() -> None:
    stages = [{"name": "interpret"}]
    assert PipelineSpec(name="p", stages=stages).review_rounds == 3
    assert PipelineSpec(name="p", stages=stages, review_rounds=1).review_rounds == 1
    with pytest.raises(ValueError, match="review_rounds"):
        PipelineSpec(name="p", stages=stages, review_rounds=0)
