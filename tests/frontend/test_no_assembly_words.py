"""Issue 28: the front-end knows no assembly. No string literal in ``frontend/`` (docstrings and comments may give
examples) holds a word that names a part or a fixed object of a shipped scene, in English, German or Chinese."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from specs import load_scene

REPO = Path(__file__).resolve().parents[2]
SCENES = ("gearset", "cranfield")
NOT_NOUNS = {
    *("1", "2", "3", "one", "two", "three", "eins", "zwei", "drei"),
    *("first", "second", "third", "erste", "erstes", "erster", "zweite", "zweites", "zweiter", "dritte", "drittes"),
    *("left", "right", "middle", "mid", "center", "centre", "top", "bottom", "back", "front", "base"),
    *("linke", "linker", "rechte", "rechter", "mittlere", "mittleres", "hintere", "vordere"),
    *("big", "large", "small", "little", "tiny", "medium", "size", "sized", "square", "double", "dual", "stacked"),
    *("große", "großes", "kleine", "kleines", "mittelgroßes", "doppeltes"),
}
"""Words of the aliases that say where, which or how big (language structure), not what the thing is."""
NOT_NOUN_CHARS = set("一二三号第根左右中间的边大小等层双联复合顶底前后子")
"""Characters of the Chinese aliases that do not name a thing (numbers, places, sizes, particles)."""


def _assembly_words() -> tuple[set[str], set[str]]:
    """The nouns of every shipped scene's part and fixed-object names: en/de words, and zh characters."""
    words: set[str] = set()
    chars: set[str] = set()
    for name in SCENES:
        for obj in load_scene(name).objects:
            if obj.kind not in ("part", "fixed"):
                continue
            words |= {w.lower() for w in re.findall(r"[^\W\d_]+", obj.id)}
            for language in ("en", "de"):
                words |= {w.lower() for a in obj.aliases.get(language, ()) for w in re.findall(r"\w+", a)}
            chars |= {c for a in obj.aliases.get("zh", ()) for c in a}
    return words - NOT_NOUNS, chars - NOT_NOUN_CHARS


def _literals(source: str) -> list[tuple[int, str]]:
    """(line, text) of every string literal of ``source`` that is not a docstring."""
    tree = ast.parse(source)
    docs = {
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)
    }
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs
    ]


def test_the_assembly_words_are_nouns_of_both_assemblies() -> None:
    words, chars = _assembly_words()
    assert {"gear", "shaft", "plate", "cover", "zahnrad", "welle", "peg", "pendulum", "spacer", "stift"} <= words
    assert {"left", "one", "first"}.isdisjoint(words)
    assert set("齿轮轴板销摆") <= chars


def _nouns_in(text: str, words: set[str]) -> set[str]:
    """The assembly nouns among the words of ``text``, also inflected ("shafts", "Wellen", "Zahnrades")."""
    said = {w.lower() for w in re.findall(r"\w+", text)}
    return {n for n in words for w in said if w == n or (len(n) >= 3 and w.startswith(n) and len(w) - len(n) <= 2)}


def test_the_scan_reads_inflected_words_and_not_docstrings() -> None:
    words, _ = _assembly_words()
    assert _nouns_in("Teile und Wellen: ", words) == {"welle"} and _nouns_in("Parts: ", words) == set()
    source = '"""Primes Whisper: "Gear assembly narration"."""\nLEAD = "Parts and shafts: "\n'
    assert [(line, sorted(_nouns_in(text, words))) for line, text in _literals(source)] == [(2, ["shaft"])]


def test_no_string_literal_in_frontend_names_a_part_or_fixture() -> None:
    words, chars = _assembly_words()
    found = []
    for path in sorted((REPO / "frontend").rglob("*.py")):
        for line, text in _literals(path.read_text(encoding="utf-8")):
            hits = _nouns_in(text, words) | set(text) & chars
            found += [f"{path.relative_to(REPO)}:{line}: {sorted(hits)} in {text!r}"] if hits else []
    assert not found, "part and fixture words are the scene's (specs/), not the front-end's:\n" + "\n".join(found)
