"""planning.keep on hand-made drafts: when a place with no part joins the step before it, and when a place that only
sounds like one says too little to be a step. The narration tests reach these rules only through whole sentences."""

from __future__ import annotations

from planning.draft import Draft
from planning.keep import _says_too_little, joins_previous
from planning.mention import Mention

GEAR = Mention(head="gear", text="the gear")
SHAFT = Mention(head="shaft", text="the shaft")
FUZZY = Mention(head="shaft", text="stab", fuzzy=True)


def _step(sentence: int, *, target: Mention | None = SHAFT) -> Draft:
    return Draft(part=GEAR, target=target, sentences=[sentence])


def test_a_place_right_after_a_step_with_no_place_is_that_steps_place() -> None:
    done = [_step(0), _step(1), _step(2, target=None)]
    assert joins_previous(Draft(target=SHAFT, sentences=[3]), done)
    assert joins_previous(Draft(target=SHAFT, sentences=[2]), done)  # the same sentence


def test_only_the_last_step_counts_and_only_when_it_lacks_a_place() -> None:
    assert not joins_previous(Draft(target=SHAFT, sentences=[3]), [_step(0), _step(1, target=None), _step(2)])
    assert not joins_previous(Draft(target=SHAFT, sentences=[1]), [])  # nothing before


def test_a_place_too_far_after_or_with_a_part_or_no_place_joins_nothing() -> None:
    done = [_step(0), _step(2, target=None)]
    assert not joins_previous(Draft(target=SHAFT, sentences=[4]), done)  # a sentence in between
    assert not joins_previous(Draft(part=GEAR, target=SHAFT, sentences=[3]), done)  # a step of its own
    assert not joins_previous(Draft(sentences=[3]), done)  # no place at all
    assert not joins_previous(Draft(target=SHAFT, sentences=[]), done)  # said nowhere


def test_a_place_only_sounding_like_one_says_too_little_without_a_particular_part() -> None:
    assert _says_too_little(Draft(target=FUZZY), bare=False)  # no part at all
    assert _says_too_little(Draft(part=GEAR, target=FUZZY), bare=True)  # a bare noun and no verb
    assert not _says_too_little(Draft(part=GEAR, target=FUZZY, verbs={"put"}), bare=True)  # a verb was heard
    assert not _says_too_little(Draft(part=GEAR, target=FUZZY), bare=False)  # a particular part
    assert not _says_too_little(Draft(part=GEAR, target=SHAFT), bare=True)  # a place heard for sure


def test_with_no_place_only_a_bare_noun_says_too_little() -> None:
    assert _says_too_little(Draft(part=GEAR), bare=True)
    assert not _says_too_little(Draft(part=GEAR), bare=False)
