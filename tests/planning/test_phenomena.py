"""Offline Stage A on the issue-14 phenomena (tests/planning/paraphrases_phenomena.py): talk that is
no step, results said as states, steps told out of order, corrections, counting and relative places,
each in English, German and Chinese, from the words alone."""

from __future__ import annotations

from collections import Counter

import pytest

from planning.errors import PlanningError
from planning.evaluate import check_rates, tda
from planning.grounding import build, relate, score
from planning.interpret import interpret_offline, sentences_of, transcript_of
from planning.parse import drafts
from schemas import Domain, Scene, Subtask
from tests.planning.paraphrases_phenomena import CASES, NO_STEP, PHENOMENA

LANGUAGES = ("en", "de", "zh")


def _ids() -> list[str]:
    seen: Counter[tuple[str, str]] = Counter()
    out = []
    for phenomenon, language, _, _ in CASES:
        seen[(phenomenon, language)] += 1
        out.append(f"{phenomenon}-{language}-{seen[(phenomenon, language)]}")
    return out


def _plan(sentences: list[str], language: str, scene: Scene, domain: Domain) -> list[Subtask]:
    return list(interpret_offline(transcript_of(sentences, language), scene, domain).subtasks)  # type: ignore[arg-type]


def test_every_phenomenon_is_covered_in_every_language() -> None:
    counts = Counter((p, lang) for p, lang, _, _ in CASES)
    assert all(counts[(p, lang)] >= 3 for p in PHENOMENA for lang in LANGUAGES), counts
    assert all(sum(counts[(p, lang)] for p in PHENOMENA) >= 10 for lang in LANGUAGES)


@pytest.mark.parametrize(("phenomenon", "language", "sentences", "expected"), CASES, ids=_ids())
def test_phenomenon_plans_exactly(
    phenomenon: str, language: str, sentences: list[str], expected: list, scene: Scene, domain: Domain
) -> None:
    del phenomenon  # in the test id
    assert [(s.skill, s.part, s.target) for s in _plan(sentences, language, scene, domain)] == expected


def test_the_set_meets_the_targets_per_language(scene: Scene, domain: Domain) -> None:
    by_language: dict[str, list[tuple[float, float, float]]] = {}
    for _, language, sentences, expected in CASES:
        plan = _plan(sentences, language, scene, domain)
        rates = check_rates(plan, scene, domain)
        truth = [Subtask(skill=a, part=b, target=c) for a, b, c in expected]
        by_language.setdefault(language, []).append((tda(plan, truth), rates.lcr, rates.svr))
    for language, rows in by_language.items():
        assert sum(r[0] for r in rows) / len(rows) >= 0.95, language
        assert all(r[1] == 1.0 and r[2] == 1.0 for r in rows), language


# Counting and relative places resolve from the words and the scene's geometry alone, without the
# scene's constraints (which would pick the one shaft a part fits anyway).
PLACES = [
    ("en", ["The big gear goes on the second shaft from the right."], "shaft2"),
    ("en", ["The big gear goes on the first shaft from the right."], "shaft3"),
    ("en", ["The big gear goes on the last shaft."], "shaft3"),
    ("en", ["The big gear goes on the shaft to the left of the right one."], "shaft2"),
    ("en", ["The big gear goes on the shaft between the other two."], "shaft2"),
    (
        "en",
        ["The small gear goes on the left shaft.", "The big gear goes on the shaft next to the small gear."],
        "shaft2",
    ),
    ("en", ["The small gear goes on the left shaft.", "The big gear goes on the shaft farthest from it."], "shaft3"),
    ("de", ["Das große Zahnrad kommt auf die dritte Welle von rechts."], "shaft1"),
    ("de", ["Das große Zahnrad kommt auf die Welle rechts neben der linken."], "shaft2"),
    (
        "de",
        ["Das kleine Zahnrad kommt auf die rechte Welle.", "Das große kommt auf die Welle neben dem kleinen."],
        "shaft2",
    ),
    ("zh", ["大齿轮装到从右数第三根轴上。"], "shaft1"),
    ("zh", ["大齿轮装到右边那根轴左边的轴上。"], "shaft2"),
    ("zh", ["小齿轮装到左边的轴上。", "大齿轮装到小齿轮旁边的轴上。"], "shaft2"),
]


@pytest.mark.parametrize(("language", "sentences", "shaft"), PLACES, ids=[f"{p[0]}-{i}" for i, p in enumerate(PLACES)])
def test_counted_and_relative_places_ground_by_geometry(
    language: str, sentences: list[str], shaft: str, scene: Scene, domain: Domain
) -> None:
    grounding = build(scene, domain)
    steps = drafts(sentences_of(transcript_of(sentences, language), grounding.vocab), grounding)  # type: ignore[arg-type]
    where = {"gear3": "shaft1"} if len(sentences) > 1 and language != "de" else {"gear3": "shaft3"}
    last = steps[-1].target
    ranked = sorted(
        ((score(last, p) + relate(last, p, grounding, where), p.id) for p in grounding.profiles if p.kind == "fixed"),
        reverse=True,
    )
    assert ranked[0][1] == shaft and ranked[0][0] > ranked[1][0], ranked


@pytest.mark.parametrize(("language", "sentences"), NO_STEP, ids=[f"{c[0]}-{i}" for i, c in enumerate(NO_STEP)])
def test_talk_about_parts_that_is_no_step_plans_nothing(
    language: str, sentences: list[str], scene: Scene, domain: Domain
) -> None:
    with pytest.raises(PlanningError):
        _plan(sentences, language, scene, domain)
