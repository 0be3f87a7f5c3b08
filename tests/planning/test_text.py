"""The tolerant tokeniser: stems, compounds, sound-alikes, Traditional characters and homophones."""

from __future__ import annotations

from planning.text import fuzzy_lookup, phonetic, simplified, tokenize
from planning.vocabulary import Vocabulary


def _heads(text: str, language: str, vocab: Vocabulary) -> list[str]:
    tokens = tokenize(text, language, vocab)  # type: ignore[arg-type]
    return [t.tag("head").value for t in tokens if t.tag("head")]  # type: ignore[union-attr]


def test_sound_alike_english_words_map_to_the_intended_head(vocab: Vocabulary) -> None:
    assert _heads("the chaff on the left", "en", vocab) == ["shaft"]
    assert _heads("the large gir", "en", vocab) == ["gear"]
    assert phonetic("chaff") != phonetic("gear")


def test_unrelated_words_do_not_fuzzy_match(vocab: Vocabulary) -> None:
    assert fuzzy_lookup("banana", "en", vocab) == ()
    assert fuzzy_lookup("hello", "en", vocab) == ()


def test_german_compounds_and_split_words(vocab: Vocabulary) -> None:
    assert [t.text for t in tokenize("aufwelle", "de", vocab)] == ["auf", "welle"]
    assert _heads("das Doppelzahnrad", "de", vocab) == ["gear"]
    assert _heads("das Zahn rad", "de", vocab) == ["gear"]
    assert tokenize("linken", "de", vocab)[0].tag("feat").feats == frozenset({"pos:l"})  # type: ignore[union-attr]


def test_chinese_homophones_and_traditional_characters(vocab: Vocabulary) -> None:
    assert simplified("齒輪插到中間的軸上") == "齿轮插到中间的轴上"
    assert _heads("大尺轮插到左边的周上", "zh", vocab) == ["gear", "shaft"]
    assert [t.text for t in tokenize("拿这个", "zh", vocab)] == ["拿", "这个"]  # known words are not re-read by sound
