"""The narrated Cranfield demonstrations (tests/data/narrations/cranfield) and the text-only held-out set
(paraphrases_cranfield) are valid ground truth: known ids, steps the scene allows, the domain's precedence kept
from the scene's initial state, sentence timings inside audio that really is 16 kHz and as long as said."""

from __future__ import annotations

import itertools
import wave
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import yaml

from schemas import Domain, Fact, Scene, Subtask
from tests.planning.paraphrases_cranfield import CASES

FOLDER = Path(__file__).resolve().parents[1] / "data" / "narrations" / "cranfield"
YAMLS = sorted(FOLDER.glob("*.yaml"))
LANGUAGES = ("en", "de", "zh")
FIELDS = ("id", "language", "style", "tts_engine", "sample_rate", "duration_s", "steps", "sentences")
SENTENCE_FIELDS = ("text", "start_s", "end_s", "step")


def _constraint(skill: str, domain: Domain) -> str:
    """The static constraint (``can_insert_to`` …) a skill's action needs over its part and target."""
    sk = domain.skill(skill)
    constraints = set(domain.names("constraint"))
    for atom in domain.action(sk.action).preconditions:
        if atom.predicate in constraints and tuple(atom.args) == (sk.part_param, sk.target_param):
            return atom.predicate
    raise AssertionError(f"skill {skill!r} has no constraint over its part and target")


def feasibility_problems(steps: list[Subtask], scene: Scene, domain: Domain) -> list[str]:
    """Why ``steps``, done in order from the scene's initial state, are not a valid demonstration ([] if they are):
    a domain skill, a movable part, a target the scene's constraint allows, no part moved twice, and every
    precedence requirement achieved before its subtask."""
    problems: list[str] = []
    skills = {s.name for s in domain.skills}
    parts = set(scene.ids("part"))
    allowed = {(f.predicate, *f.args) for f in scene.constraints}
    state: set[Fact] = set(scene.initial_state.facts)
    for i, step in enumerate(steps):
        if step.skill not in skills:
            problems.append(f"step {i} {step}: skill not in the domain {sorted(skills)}")
            continue
        if step.part not in parts:
            problems.append(f"step {i} {step}: {step.part!r} is no movable part {sorted(parts)}")
        if step.target not in scene.ids():
            problems.append(f"step {i} {step}: {step.target!r} is no scene object")
        constraint = _constraint(step.skill, domain)
        if (constraint, step.part, step.target) not in allowed:
            problems.append(f"step {i} {step}: no {constraint}({step.part}, {step.target}) in the scene")
        for k, req in domain.requirements(step):
            missing = [str(f) for f in req.requires if f not in state]
            if missing:
                problems.append(f"step {i} {step}: precedence #{k} needs {missing} first")
        state.add(Fact(predicate=domain.skill(step.skill).relation, args=(step.part, step.target)))
    moved = Counter(s.part for s in steps)
    problems += [f"{p} moved {n} times" for p, n in moved.items() if n > 1]
    return problems


def _load(path: Path) -> dict[str, Any]:
    doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert isinstance(doc, dict), path
    return doc


def test_the_folder_holds_enough_demonstrations_in_every_language() -> None:
    languages = Counter(_load(p)["language"] for p in YAMLS)
    assert len(YAMLS) >= 15, [p.name for p in YAMLS]
    assert all(languages[lang] >= 4 for lang in LANGUAGES), languages
    assert languages["en"] >= 7, languages


@pytest.mark.parametrize("path", YAMLS, ids=[p.stem for p in YAMLS])
def test_demonstration_is_valid_ground_truth(path: Path, cf_scene: Scene, cf_domain: Domain) -> None:
    doc = _load(path)
    assert [f for f in FIELDS if f not in doc] == [], path.name
    assert doc["id"] == path.stem
    assert doc["language"] in LANGUAGES
    assert isinstance(doc["style"], str) and doc["style"]
    assert isinstance(doc["tts_engine"], str) and doc["tts_engine"]
    assert doc["sample_rate"] == 16000
    steps = [Subtask.model_validate(s) for s in doc["steps"]]
    assert 1 <= len(steps) <= 5
    assert feasibility_problems(steps, cf_scene, cf_domain) == []

    sentences = doc["sentences"]
    assert sentences
    for s in sentences:
        assert [f for f in SENTENCE_FIELDS if f not in s] == [], s
        assert isinstance(s["text"], str) and s["text"].strip()
        assert s["step"] is None or (isinstance(s["step"], int) and 0 <= s["step"] < len(steps)), s
    described = {s["step"] for s in sentences if s["step"] is not None}
    assert described == set(range(len(steps))), "every step is described by at least one sentence"

    bounds = [b for s in sentences for b in (s["start_s"], s["end_s"])]
    assert all(isinstance(b, (int, float)) for b in bounds)
    assert all(a < b for a, b in itertools.pairwise(bounds)), "timings strictly increase"
    assert bounds[0] >= 0 and bounds[-1] <= doc["duration_s"]

    wav = path.with_suffix(".wav")
    assert wav.is_file(), f"{wav.name} is missing"
    with wave.open(str(wav), "rb") as w:
        assert (w.getframerate(), w.getnchannels(), w.getsampwidth()) == (16000, 1, 2)
        seconds = w.getnframes() / w.getframerate()
    assert abs(seconds - doc["duration_s"]) <= 0.05, (seconds, doc["duration_s"])


def test_the_held_out_paraphrases_are_valid_and_feasible(cf_scene: Scene, cf_domain: Domain) -> None:
    assert len(CASES) >= 45
    languages = Counter(lang for lang, _, _ in CASES)
    assert all(languages[lang] >= 15 for lang in LANGUAGES), languages
    for lang, sentences, expected in CASES:
        assert lang in LANGUAGES
        assert sentences and all(isinstance(s, str) and s.strip() for s in sentences), sentences
        assert 1 <= len(expected) <= 5, sentences
        steps = [Subtask(skill=s, part=p, target=t) for s, p, t in expected]
        assert feasibility_problems(steps, cf_scene, cf_domain) == [], sentences


def test_the_feasibility_check_catches_a_broken_order(cf_scene: Scene, cf_domain: Domain) -> None:
    """The check itself is not vacuous: precedence, constraints and unknown ids each fail it."""
    spacer_first = [Subtask(skill="insert", part="left_spacer", target="left_peg")]
    wrong_peg = [Subtask(skill="insert", part="separator", target="right_peg")]
    plate_early = [Subtask(skill="place", part="front_plate", target="back_plate")]
    unknown = [Subtask(skill="engage", part="gear1", target="shaft1")]
    for steps in (spacer_first, wrong_peg, plate_early, unknown):
        assert feasibility_problems(steps, cf_scene, cf_domain), steps
