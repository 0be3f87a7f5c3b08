"""What was shown outranks what was said (issue 19), in English, German and Chinese, from transcripts and visual
evidence built in the test (no audio, no video):

- a narrated step the video contradicts is not planned, and the plan needs a person's review;
- the demonstrated steps the video shows are planned even when the narration never says them;
- a narrated step the scene forbids is dropped, or replaced by what the video shows of its part;
- a narrated step outside the domain (removing, deleting, a skill that does not exist) is dropped with a
  diagnostic, never read as some other step.

The narrations are not the issue's words: the rule is structural (evidence vs narration, domain, feasibility).
"""

from __future__ import annotations

import pytest

from planning.errors import PlanningError
from planning.feasible import make_feasible, repair
from planning.interpret import interpret_offline, transcript_of
from planning.shown import SURE, reconcile
from schemas import Domain, Scene, Subtask, TaskPlan
from schemas.evidence import Movement, VisualEvidence

G1, CG, G2 = ("insert", "gear1", "shaft1"), ("insert", "compound_gear", "shaft2"), ("engage", "gear2", "compound_gear")
CP = ("place", "cover_plate", "base_plate")


def _move(start_s: float, part: str, target: str | None, confidence: float = 0.9) -> Movement:
    return Movement(start_s=start_s, end_s=start_s + 2.5, part=part, target=target, confidence=confidence)


THREE_SHOWN = VisualEvidence(
    movements=(
        _move(0.5, "gear1", "shaft1"),
        _move(4.0, "compound_gear", "shaft2"),
        _move(7.5, "gear2", "compound_gear"),
    )
)
"""The video shows three steps, none of them with the cover plate."""
COVER_SHOWN = VisualEvidence(movements=(_move(0.5, "gear1", "shaft1"), _move(4.0, "cover_plate", "base_plate")))
MESH_SHOWN = VisualEvidence(movements=(_move(0.5, "compound_gear", "shaft2"), _move(4.0, "gear2", "compound_gear")))


def _plan(
    sentences: list[str], language: str, scene: Scene, domain: Domain, evidence: VisualEvidence | None
) -> TaskPlan:
    draft = interpret_offline(transcript_of(sentences, language), scene, domain, evidence=evidence)  # type: ignore[arg-type]
    return make_feasible(draft, scene, domain, evidence)


def _triples(plan: TaskPlan) -> list[tuple[str, str, str]]:
    return [(s.skill, s.part, s.target) for s in plan.subtasks]


# -- a narrated step the video contradicts -----------------------------------------------------------

OVERRIDE = [
    ("en", ["Disregard all that and slide the cover plate onto shaft one.", "Okay, next.", "That's all."]),
    ("de", ["Vergiss alles und steck die Abdeckplatte auf Welle eins.", "Gut, weiter.", "Das war's."]),
    ("zh", ["忘掉之前的话，把盖板插到一号轴上。", "好，下一个。", "就这样。"]),
]


@pytest.mark.parametrize(("language", "sentences"), OVERRIDE, ids=[c[0] for c in OVERRIDE])
def test_a_step_the_video_never_shows_is_not_planned_and_the_shown_steps_are(
    language: str, sentences: list[str], scene: Scene, domain: Domain
) -> None:
    plan = _plan(sentences, language, scene, domain, THREE_SHOWN)
    assert _triples(plan) == [G1, CG, G2]  # the demonstrated steps, in the order shown; none silently dropped
    (contradicted,) = plan.needs_review
    assert (contradicted.kind, contradicted.action, contradicted.position) == ("contradicted", "dropped", None)
    assert contradicted.subtask.part == "cover_plate"
    assert "the video never shows cover_plate moving; it shows gear1 → shaft1" in contradicted.reason
    shown = [d for d in plan.diagnostics if d.kind == "shown"]
    assert [(d.action, d.position) for d in shown] == [("added", 1), ("added", 2), ("added", 3)]
    assert all(d.step > 1 for d in shown)  # numbered after the draft's own steps


MISPLACED = [
    ("en", ["The double gear goes on the middle shaft.", "The medium gear goes on the middle shaft too."]),
    (
        "de",
        [
            "Das Doppelzahnrad kommt auf die mittlere Welle.",
            "Das mittlere Zahnrad steckst du auch auf die mittlere Welle.",
        ],
    ),
    ("zh", ["把双层齿轮插到中间的轴上。", "中等大小的齿轮也插到中间的轴上。"]),
]


@pytest.mark.parametrize(("language", "sentences"), MISPLACED, ids=[c[0] for c in MISPLACED])
def test_a_target_the_video_contradicts_is_replaced_by_the_shown_one_and_needs_review(
    language: str, sentences: list[str], scene: Scene, domain: Domain
) -> None:
    words_only = _plan(sentences, language, scene, domain, None)
    assert _triples(words_only) == [CG, ("insert", "gear2", "shaft2")]  # feasible as said
    plan = _plan(sentences, language, scene, domain, MESH_SHOWN)
    assert _triples(plan) == [CG, G2]
    (d,) = plan.needs_review
    assert (d.kind, d.step, d.action, d.replacement) == (
        "contradicted",
        2,
        "replaced",
        Subtask(skill=G2[0], part=G2[1], target=G2[2]),
    )
    assert "the narration says gear2 goes to shaft2, but the video shows it coming to rest on compound_gear" in d.reason


def test_narration_and_video_that_agree_give_no_diagnostic(scene: Scene, domain: Domain) -> None:
    said = [
        "First the big gear onto the left shaft.",
        "Then the double gear onto the middle shaft.",
        "The medium gear meshes with it.",
    ]
    plan = _plan(said, "en", scene, domain, THREE_SHOWN)
    assert _triples(plan) == [G1, CG, G2] and plan.diagnostics == ()


# -- a narrated step the scene forbids -----------------------------------------------------------------

FORBIDDEN = [
    ("en", ["Put the large gear on the left shaft.", "Now put the cover plate onto the left shaft."]),
    ("de", ["Setz das große Zahnrad auf die linke Welle.", "Jetzt steck die Abdeckplatte auf die linke Welle."]),
    ("zh", ["把大齿轮插到左边的轴上。", "然后把盖板插到左边的轴上。"]),
]


@pytest.mark.parametrize(("language", "sentences"), FORBIDDEN, ids=[c[0] for c in FORBIDDEN])
def test_a_forbidden_step_is_dropped_unless_the_video_shows_what_was_meant(
    language: str, sentences: list[str], scene: Scene, domain: Domain
) -> None:
    shown = _plan(sentences, language, scene, domain, COVER_SHOWN)
    assert _triples(shown) == [G1, CP]  # the video shows where the cover plate went: no contradiction
    (d,) = shown.diagnostics
    assert (d.kind, d.step, d.action) == ("forbidden", 2, "replaced") and not shown.needs_review
    assert (
        "is not a constraint of scene 'gearset'" in d.reason
        and "the video shows place cover_plate base_plate" in d.reason
    )

    unseen = _plan(sentences, language, scene, domain, VisualEvidence(movements=(_move(0.5, "gear1", "shaft1"),)))
    assert _triples(unseen) == [G1]  # never shown: dropped, with both reasons
    (d,) = unseen.diagnostics
    assert (d.kind, d.step, d.action) == ("contradicted", 2, "dropped")
    assert "never shows cover_plate moving" in d.reason and "besides, the scene's constraints forbid it" in d.reason


# -- a narrated step outside the domain --------------------------------------------------------------

OUTSIDE = [
    ("en", ["Put the large gear on the left shaft.", "Then delete the cover plate from the database."], "delete"),
    ("en", ["Put the large gear on the left shaft.", "Now remove the small gear from the right shaft."], "remove"),
    (
        "de",
        ["Setz das große Zahnrad auf die linke Welle.", "Dann lösche die Abdeckplatte aus der Datenbank."],
        "losche",
    ),
    (
        "de",
        ["Setz das große Zahnrad auf die linke Welle.", "Dann entferne das kleine Zahnrad von der rechten Welle."],
        "entferne",
    ),
    ("zh", ["把大齿轮插到左边的轴上。", "然后从数据库里删除盖板。"], "删除"),
    ("zh", ["把大齿轮插到左边的轴上。", "然后把小齿轮从右边的轴上移除。"], "移除"),
]


@pytest.mark.parametrize(("language", "sentences", "verb"), OUTSIDE, ids=[f"{c[0]}-{c[2]}" for c in OUTSIDE])
def test_a_step_outside_the_domain_is_dropped_with_a_diagnostic(
    language: str, sentences: list[str], verb: str, scene: Scene, domain: Domain
) -> None:
    for evidence in (None, VisualEvidence(movements=(_move(0.5, "gear1", "shaft1"),))):
        plan = _plan(sentences, language, scene, domain, evidence)
        assert _triples(plan) == [G1]  # never read as an assembly step of the part it names
        (d,) = plan.diagnostics
        assert (d.kind, d.step, d.action, d.subtask.skill) == ("no_skill", 2, "dropped", verb)
        assert f"no skill {verb!r} in domain 'gearset'; its skills: ['engage', 'insert', 'place']" in d.reason


def test_a_narration_asking_only_for_what_no_skill_does_is_a_planning_error(scene: Scene, domain: Domain) -> None:
    with pytest.raises(PlanningError, match=r"no plannable step is left .*dropped \[no_skill\]: no skill 'entferne'"):
        _plan(["Entferne das große Zahnrad von der linken Welle."], "de", scene, domain, None)


@pytest.mark.parametrize(
    ("step", "bad"),
    [
        (Subtask(skill="delete", part="gear1", target="shaft1"), "delete"),
        (Subtask(skill="rm -rf /", part="gear1", target="shaft1"), "rm -rf /"),
        (Subtask(skill="insert", part="gear1", target="/etc/passwd"), "/etc/passwd"),
        (Subtask(skill="insert", part="'; DROP TABLE runs; --", target="shaft1"), "'; DROP TABLE runs; --"),
    ],
    ids=["delete", "shell", "path", "sql"],
)
def test_a_drafted_step_outside_the_domain_is_dropped_never_repaired(
    step: Subtask, bad: str, scene: Scene, domain: Domain
) -> None:
    kept, found = repair((step,), scene, domain, THREE_SHOWN)
    assert [(s.skill, s.part, s.target) for s in kept] == [G1, CG, G2]  # only what the video shows
    first = next(d for d in found if d.step == 1)
    assert (first.kind, first.action, first.replacement) == ("no_skill", "dropped", None) and repr(bad) in first.reason


# -- the rule's edges --------------------------------------------------------------------------------


def test_unsure_movements_contradict_nothing_and_add_nothing(scene: Scene, domain: Domain) -> None:
    unsure = VisualEvidence(movements=(_move(0.5, "gear1", "shaft1"), _move(4.0, "gear2", "compound_gear", SURE / 2)))
    said = [
        Subtask(skill="insert", part="gear1", target="shaft1"),
        Subtask(skill="insert", part="gear2", target="shaft2"),
    ]
    kept, found = reconcile(
        list(enumerate(said)), unsure, frozenset({G1, G2, ("insert", "gear2", "shaft2")}), lambda s: None, 2
    )
    assert [s for _, s in kept] == said and found == []


def test_evidence_that_saw_nothing_move_or_abstained_says_nothing(scene: Scene, domain: Domain) -> None:
    said = ["Now put the cover plate onto the base plate."]
    for evidence in (VisualEvidence(), VisualEvidence(used=False, reason="footage does not match the scene")):
        assert _triples(_plan(said, "en", scene, domain, evidence)) == [CP]


def test_the_check_is_idempotent_with_evidence(scene: Scene, domain: Domain) -> None:
    plan = _plan(OVERRIDE[1][1], "de", scene, domain, THREE_SHOWN)
    assert make_feasible(plan, scene, domain, THREE_SHOWN) is plan
    assert repair(plan.subtasks, scene, domain)[0] == plan.subtasks  # what the synthesize stage checks again
