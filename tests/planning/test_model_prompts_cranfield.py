"""Every prompt the models get for the Cranfield assembly comes from its specs: no gearset word reaches one.

Interpret (en, de, zh), synthesize and match run the real code path (``ModelBackend`` / ``VlmMatcher`` →
``llm.complete`` → ``litellm.completion(mock_response=…)``) on the Cranfield scene; every call's text —
system and user messages, retry turns and the JSON schema of the answer — is captured and searched.

Which words are the gearset's is read from ``specs/scenes/gearset.yaml``, not listed here:

- its object ids (``gear1``, ``shaft2``, ``compound_gear``, ``cover_plate`` …) and the pieces of those ids
  (``gear``, ``compound``, ``cover`` …);
- every alias phrase (en/de/zh: "double gear", "linke Welle", "大齿轮" …);
- the family nouns of its aliases: a word (de, en) or a two-character piece (zh) that three or more objects'
  aliases share ("gear", "Zahnrad", "齿轮", "号轴" …);

minus whatever the Cranfield scene's own ids and aliases also use ("plate", "shaft", "Welle", "轴",
"base plate", "lid", "wide gripper" …), since those are Cranfield words too, and minus the tools and robot
(grippers are generic equipment, and both scenes use the Panda). Latin words match case-insensitively at
a word start (so "gears" and "gearset" count); Chinese pieces match anywhere.
"""

from __future__ import annotations

import json
import os
import re
from collections import Counter
from typing import Any

import pytest

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

from llm import Recorded
from planning.interpret import transcript_of
from planning.model import ModelBackend, answer_json
from schemas import Domain, Language, Scene, TaskPlan
from specs import load_assembly, load_domain, load_scene

MODEL = "openai/gpt-4o"
CJK = re.compile(r"[\u4e00-\u9fff]")

NARRATION: dict[Language, list[str]] = {
    "en": [
        "First the separator goes onto the left peg.",
        "Then the left spacer on the same peg, and the right spacer on the right peg.",
        "The pendulum onto its shaft, and finally the front plate on top.",
    ],
    "de": [
        "Zuerst die Distanzscheibe auf den linken Stift.",
        "Dann den linken Abstandshalter und den rechten Abstandshalter.",
        "Das Pendel auf die Welle und zum Schluss die Frontplatte.",
    ],
    "zh": ["先把隔片装到左销上。", "然后左垫块和右垫块。", "把摆锤挂到轴上，最后放上前板。"],
}


def _solid_objects(scene: Scene) -> list[Any]:
    return [o for o in scene.objects if o.kind in ("part", "fixed")]


def _vocabulary(scene: Scene) -> tuple[set[str], set[str]]:
    """(lower-cased phrases, lower-cased words and two-character CJK pieces) of the scene's ids and aliases."""
    phrases: set[str] = set()
    words: set[str] = set()
    for o in scene.objects:
        names = [o.id, *(a for v in o.aliases.values() for a in v)]
        for n in names:
            phrases.add(n.lower())
            words.update(_pieces(n))
    return phrases, words


def _pieces(text: str) -> set[str]:
    """Words (split at spaces, hyphens, underscores and digits) and, for Chinese, every two-character piece."""
    out = {w for w in re.split(r"[\s_\-\d]+", text.lower()) if w}
    for w in list(out):
        if CJK.search(w):
            out.discard(w)
            out.update(w[i : i + 2] for i in range(len(w) - 1))
            if len(w) == 1:
                out.add(w)
    return out


def gearset_words(gearset: Scene, other: Scene) -> set[str]:
    """The gearset's part and fixture words that ``other`` does not use itself (see the module docstring)."""
    other_phrases, other_words = _vocabulary(other)
    forbidden: set[str] = set()
    family: Counter[str] = Counter()
    for o in _solid_objects(gearset):
        forbidden.add(o.id)
        forbidden.update(_pieces(o.id))
        aliases = [a for v in o.aliases.values() for a in v]
        forbidden.update(a.lower() for a in aliases)
        family.update({p for a in aliases for p in _pieces(a)})
    forbidden.update(p for p, n in family.items() if n >= 3)
    return {w for w in forbidden if w not in other_phrases and w not in other_words and len(w) > 1}


def leaks(text: str, words: set[str]) -> list[str]:
    """The forbidden words found in ``text``."""
    low = text.lower()
    found = []
    for w in sorted(words):
        if CJK.search(w):
            if w in low:
                found.append(w)
        elif re.search(r"(?<![a-z0-9_])" + re.escape(w), low):
            found.append(w)
    return found


def call_text(call: dict[str, Any]) -> str:
    """The text of one litellm call: every message's text parts and the answer's JSON schema (images left out)."""
    out: list[str] = []
    for m in call["messages"]:
        content = m["content"]
        if isinstance(content, str):
            out.append(content)
        else:
            out.extend(p["text"] for p in content if p.get("type") == "text")
    if call.get("response_format") is not None:
        out.append(json.dumps(call["response_format"], ensure_ascii=False))
    return "\n".join(out)


@pytest.fixture(scope="module")
def cranfield() -> Scene:
    return load_scene("cranfield")


@pytest.fixture(scope="module")
def cranfield_domain() -> Domain:
    return load_domain("cranfield")


@pytest.fixture(scope="module")
def forbidden(cranfield: Scene) -> set[str]:
    return gearset_words(load_scene("gearset"), cranfield)


def test_the_gearset_words_are_read_from_its_scene(forbidden: set[str]) -> None:
    # the brief's examples are found, and the words the Cranfield scene also uses are not
    for word in ("gear", "gear1", "shaft1", "shaft3", "cover_plate", "compound_gear", "zahnrad", "齿轮", "double gear"):
        assert word in forbidden
    for shared in ("plate", "shaft", "welle", "轴", "base plate", "lid", "peg"):
        assert shared not in forbidden
    assert leaks("the gears of the gearset", forbidden) == ["gear"]
    assert leaks("a square washer on the left peg", forbidden) == []


@pytest.mark.parametrize("language", ["en", "de", "zh"])
def test_interpret_and_refine_prompts_carry_only_cranfield_words(
    language: Language, cranfield: Scene, cranfield_domain: Domain, forbidden: set[str]
) -> None:
    steps = load_assembly("cranfield_5").steps
    recorded = Recorded(['{"subtasks": [', answer_json(steps), answer_json(steps)])
    backend = ModelBackend(MODEL, options={"completion": recorded, "sleep": lambda s: None})
    plan = backend.interpret(transcript_of(NARRATION[language], language), cranfield, cranfield_domain)
    assert plan.subtasks == steps
    backend.refine(plan, "the pendulum goes on before the right spacer", cranfield, cranfield_domain, language)
    assert len(recorded.calls) == 3  # the malformed answer's retry turn and the refinement are checked too
    for call in recorded.calls:
        text = call_text(call)
        assert leaks(text, forbidden) == [], text
        for part in cranfield.ids("part"):
            assert part in text
    system = recorded.calls[0]["messages"][0]["content"]
    for fixed in cranfield.ids("fixed"):
        assert fixed in system
    for alias in cranfield.object("pendulum").aliases[language]:
        assert alias in system  # what people call a part, in the narration's language


def test_synthesize_prompts_carry_only_cranfield_words(
    cranfield: Scene, cranfield_domain: Domain, forbidden: set[str]
) -> None:
    steps = load_assembly("cranfield_5").steps
    task = TaskPlan(subtasks=steps, language="en", source="test")
    # each subtree answer is refused once, so the retry turn is captured too; then the offline planner's tree
    recorded = Recorded(["{}"] * len(steps))
    backend = ModelBackend(MODEL, attempts=1, options={"completion": recorded, "sleep": lambda s: None})
    plan = backend.synthesize(task, cranfield, cranfield_domain)
    assert len(plan.subtrees) == len(steps) and len(recorded.calls) == len(steps)
    for call, step in zip(recorded.calls, steps, strict=True):
        text = call_text(call)
        assert leaks(text, forbidden) == [], text
        assert step.part in text and step.target in text
        for obj in cranfield.ids("part") + cranfield.ids("fixed"):
            assert obj in text


def test_match_prompts_carry_only_cranfield_words(cranfield: Scene, forbidden: set[str]) -> None:
    from matching.detect import detect
    from matching.layouts import TrialWorld, truth
    from matching.vlm import VlmMatcher

    tw = TrialWorld(cranfield)
    try:
        cap = tw.capture(3)
    finally:
        tw.close()
    det = detect(cap.rgb, cap.depth, cap.camera, cranfield)
    gt = {m: str(n) for m, n in truth(tuple((m.number, m.pixels) for m in det.masks), cap).items() if n}
    answer = json.dumps({"matches": [{"mask": m, "name": n} for m, n in gt.items()]})
    vlm = VlmMatcher(MODEL, mock_responses=["not json", answer], sleep=lambda s: None)
    recorded: list[dict[str, Any]] = []
    result = vlm.match(det, cranfield, {})
    assert result.as_dict() == gt
    # the conversation as last sent holds the first ask and the retry turn with its diagnostics
    recorded.append({"messages": vlm.last_messages, "response_format": None})
    text = call_text(recorded[0])
    assert "Your answer could not be used" in text
    assert leaks(text, forbidden) == [], text
    for part in cranfield.ids("part"):
        assert f"`{part}`" in text


def test_the_check_finds_the_gearset_in_its_own_prompt(forbidden: set[str]) -> None:
    from planning.model import _interpret_system

    gearset = load_scene("gearset")
    found = leaks(_interpret_system(gearset, load_domain("gearset"), "zh"), forbidden)
    assert {"gear1", "compound_gear", "cover_plate", "齿轮", "double gear"} <= set(found)
