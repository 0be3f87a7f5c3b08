"""Chinese 把/将 (the disposal construction) marks its object as acted on, even when Whisper mishears the verb."""

from __future__ import annotations

import pytest

from planning.interpret import interpret_offline
from schemas import Domain, Scene, Transcript
from schemas.media import Segment


def _plan(texts: list[str], scene: Scene, domain: Domain) -> list[tuple[str, str, str]]:
    segments = tuple(Segment(start=4.0 * i, end=4.0 * i + 3.0, text=t) for i, t in enumerate(texts))
    plan = interpret_offline(Transcript(language="zh", segments=segments), scene, domain)
    return [(s.skill, s.part, s.target) for s in plan.subtasks]


@pytest.mark.parametrize(
    "middle",
    [
        "然后我把中翅轮跌在双层翅轮上面，",  # 叠 heard as 跌, 齿轮 as 翅轮 (seen from Whisper on a rendered demo)
        "然后将中翅轮跌到双层翅轮上，",
    ],
)
def test_a_disposal_clause_with_a_misheard_verb_is_still_a_step(middle: str, scene: Scene, domain: Domain) -> None:
    texts = ["我先把双层齿轮插到中间的轴上。", middle, "让它们要和。", "最后把小齿轮插到右边的轴上。"]
    assert _plan(texts, scene, domain) == [
        ("insert", "compound_gear", "shaft2"),
        ("engage", "gear2", "compound_gear"),
        ("insert", "gear3", "shaft3"),
    ]


def test_a_part_named_in_passing_without_disposal_is_still_no_step(scene: Scene, domain: Domain) -> None:
    texts = ["这套小齿轮是我自己做的。", "先把大齿轮插到左边的轴上。"]
    assert _plan(texts, scene, domain) == [("insert", "gear1", "shaft1")]
