"""The stages that read narration know no assembly: no string literal in ``planning/`` or ``frontend/`` holds a
part or fixture word of a shipped scene (its kinds' nouns and modifiers, in any language). Docstrings and
comments may give examples; the words themselves come from ``specs/``."""

from __future__ import annotations

import ast
import re
from pathlib import Path

from schemas import LANGUAGES
from specs import load_scene
from tests.test_ids_are_data import _docstrings

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("planning", "frontend")
ALWAYS = {"gear", "shaft", "plate", "cover", "peg", "pin", "pendulum", "spacer", "separator", "齿轮", "轴", "板", "销"}
"""Words of the two shipped assemblies a scan must know even if a spec stopped listing them."""
EVERYDAY = {"top", "base", "link", "front", "back", "double", "arm", "bar", "block", "set"}
"""Words a scene also uses for its things that are plain language too ("on top of", Whisper's "base" model, German
"link" for left): the planner's structure may say them."""


def assembly_words() -> set[str]:
    """Every noun and modifier word of every shipped scene, folded to lower case (everyday words excepted)."""
    words = set(ALWAYS)
    for path in sorted((REPO / "specs" / "scenes").glob("*.yaml")):
        scene = load_scene(path)
        for by_language in (*scene.words.nouns.values(), *scene.words.modifiers.values()):
            for language in LANGUAGES:
                words |= {w.casefold() for w in by_language.get(language, ())}
    return words - EVERYDAY


def _hits(text: str, words: set[str]) -> list[str]:
    folded = text.casefold()
    latin = set(re.findall(r"[a-z_äöüß]+", folded))  # "before_post" is a name, not the word "post"
    return sorted(w for w in words if (w in latin if _latin(w) else w in folded))


def _latin(word: str) -> bool:
    return all(c.isascii() or c in "äöüß" for c in word)


def words_in_literals(source: str, words: set[str]) -> list[tuple[int, str]]:
    """(line, word) for each string literal (docstrings excepted) of ``source`` holding one of ``words``."""
    tree = ast.parse(source)
    docs = _docstrings(tree)
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
            out += [(node.lineno, w) for w in _hits(node.value, words) if " " not in w]
    return out


def test_the_scan_finds_a_word_in_a_literal_and_not_in_a_docstring_or_inside_another_word() -> None:
    words = {"gear", "轴"}
    source = (
        '"""A gear."""\nA = "the gear"\nB = "gearbox"\nC = "中间的轴"\n\ndef f():\n    """轴 again."""\n    return 1\n'
    )
    assert words_in_literals(source, words) == [(2, "gear"), (4, "轴")]


def test_no_string_literal_in_planning_or_frontend_holds_a_part_or_fixture_word() -> None:
    words = assembly_words()
    assert {"cog", "zahnrad", "pendel", "垫块", "lid"} <= words  # the specs' words, not only the fixed list
    found = []
    for package in PACKAGES:
        for path in sorted((REPO / package).rglob("*.py")):
            found += [
                f"{path.relative_to(REPO)}:{line}: {w!r}" for line, w in words_in_literals(path.read_text(), words)
            ]
    assert not found, "part or fixture words belong in specs/scenes (words:), not in code:\n" + "\n".join(found)
