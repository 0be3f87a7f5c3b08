"""The tolerant tokeniser: stems, compounds, sound-alikes, Traditional characters and homophones."""

from __future__ import annotations

from planning.text import fuzzy_lookup, phonetic, simplified, tokenize


def _heads(text: str, language: str) -> list[str]:
    return [t.tag("head").value for t in tokenize(text, language) if t.tag("head")]  # type: ignore[arg-type,union-attr]


def test_sound_alike_english_words_map_to_the_intended_head() -> None:
    assert _heads("the chaff on the left", "en") == ["shaft"]
    assert _heads("the large gir", "en") == ["gear"]
    assert phonetic("chaff") != phonetic("gear")


def test_unrelated_words_do_not_fuzzy_match() -> None:
    assert fuzzy_lookup("banana", "en") == ()
    assert fuzzy_lookup("hello", "en") == ()


def test_german_compounds_and_split_words() -> None:
    assert [t.text for t in tokenize("aufwelle", "de")] == ["auf", "welle"]
    assert _heads("das Doppelzahnrad", "de") == ["gear"]
    assert _heads("das Zahn rad", "de") == ["gear"]
    assert tokenize("linken", "de")[0].tag("feat").feats == frozenset({"pos:l"})  # type: ignore[union-attr]


def test_chinese_homophones_and_traditional_characters() -> None:
    assert simplified("齒輪插到中間的軸上") == "齿轮插到中间的轴上"
    assert _heads("大尺轮插到左边的周上", "zh") == ["gear", "shaft"]
    assert [t.text for t in tokenize("拿这个", "zh")] == ["拿", "这个"]  # known words are not re-read by sound
