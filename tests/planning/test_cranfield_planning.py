"""The offline planner on the second assembly, from its specs alone: the Cranfield narrations' sentences and the
held-out Cranfield paraphrases plan per language at the targets, and the vocabulary is the scene's own."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import yaml

from planning.evaluate import simulated_feedback, tda
from planning.grounding import build
from planning.interpret import interpret_offline, transcript_of
from planning.refine import refine_offline
from planning.text import tokenize
from planning.vocabulary import vocabulary
from schemas import Domain, Language, Scene, Subtask
from tests.planning.paraphrases_cranfield import CASES

FOLDER = Path(__file__).resolve().parents[1] / "data" / "narrations" / "cranfield"


def _plan(sentences: list[str], language: Language, scene: Scene, domain: Domain) -> list[Subtask]:
    return list(interpret_offline(transcript_of(sentences, language), scene, domain).subtasks)


def test_the_narrations_sentences_plan_exactly_and_one_review_fixes_the_rest(
    cf_scene: Scene, cf_domain: Domain
) -> None:
    initial: dict[str, list[float]] = defaultdict(list)
    refined: dict[str, list[float]] = defaultdict(list)
    for path in sorted(FOLDER.glob("*.yaml")):
        item = yaml.safe_load(path.read_text(encoding="utf-8"))
        truth = [Subtask(**s) for s in item["steps"]]
        language = item["language"]
        plan = interpret_offline(transcript_of([s["text"] for s in item["sentences"]], language), cf_scene, cf_domain)
        initial[language].append(tda(plan.subtasks, truth))
        feedback = simulated_feedback(plan.subtasks, truth, language, cf_scene, cf_domain)
        after = refine_offline(plan, feedback, language, cf_scene, cf_domain) if feedback else plan
        refined[language].append(tda(after.subtasks, truth))
    assert set(initial) == {"en", "de", "zh"}
    for language, rates in initial.items():
        assert sum(rates) / len(rates) >= 0.95, (language, rates)
        assert sum(refined[language]) / len(refined[language]) == 1.0, (language, refined[language])


def test_the_held_out_paraphrases_meet_the_target_per_language(cf_scene: Scene, cf_domain: Domain) -> None:
    hits: dict[str, list[bool]] = defaultdict(list)
    for language, sentences, expected in CASES:
        got = [(s.skill, s.part, s.target) for s in _plan(sentences, language, cf_scene, cf_domain)]  # type: ignore[arg-type]
        hits[language].append(got == [tuple(e) for e in expected])
    for language, ok in hits.items():
        assert sum(ok) / len(ok) >= 0.85, (language, f"{sum(ok)}/{len(ok)}")


def test_each_scene_knows_its_own_nouns_and_not_the_others(
    cf_scene: Scene, cf_domain: Domain, scene: Scene, domain: Domain
) -> None:
    cranfield, gearset = vocabulary(cf_scene, cf_domain), vocabulary(scene, domain)

    def heads(text: str, language: Language, vocab: object) -> list[str]:
        return [t.tag("head").value for t in tokenize(text, language, vocab) if t.tag("head")]  # type: ignore[arg-type,union-attr]

    assert heads("the washer on the pin", "en", cranfield) == ["separator", "peg"]
    assert heads("das Pendel auf die Welle", "de", cranfield) == ["pendulum", "shaft"]
    assert heads("把垫块装到销上", "zh", cranfield) == ["spacer", "peg"]
    assert heads("the cog on the pin", "en", gearset) == ["gear", "shaft"]  # the gearset's own reading of "pin"
    assert "gear" not in heads("the gear", "en", cranfield)  # no gearset word is a thing of the Cranfield scene
    assert heads("the pendulum", "en", gearset) == []


def test_a_things_name_is_read_exactly_never_as_a_sound_alike(cf_scene: Scene, cf_domain: Domain) -> None:
    vocab = vocabulary(cf_scene, cf_domain)
    for obj in cf_scene.objects:
        for language, names in obj.aliases.items():
            if obj.kind not in ("part", "fixed") or language == "zh":
                continue
            for token in tokenize(" ".join(names), language, vocab):
                assert not token.fuzzy, (obj.id, language, token.text)


def test_profiles_rank_sizes_and_read_colours_from_the_geometry(cf_scene: Scene, cf_domain: Domain) -> None:
    grounding = build(cf_scene, cf_domain)
    assert {"len:s", "size:s"} <= grounding.profile("left_spacer").feats  # the shorter of the two spacers
    assert {"len:l", "size:l"} <= grounding.profile("right_spacer").feats
    assert "col:blue" in grounding.profile("separator").feats
    assert "col:yellow" in grounding.profile("pendulum").feats  # brass
    assert grounding.rows == (("left_peg", "pendulum_shaft", "right_peg"),)
    assert grounding.fixed_kind("peg") and not grounding.fixed_kind("plate")


def test_constraints_the_scene_does_not_state_come_from_its_geometry(cf_scene: Scene, cf_domain: Domain) -> None:
    from planning.interpret import infer_constraints

    silent = cf_scene.model_copy(update={"constraints": ()})
    steps = [
        Subtask(skill="insert", part="separator", target="left_peg"),
        Subtask(skill="place", part="front_plate", target="back_plate"),
    ]
    found = {(c.predicate, c.o1, c.o2) for c in infer_constraints(steps, silent, cf_domain)}
    assert ("can_insert_to", "separator", "left_peg") in found  # its hole fits over the peg
    assert ("can_place_on", "front_plate", "back_plate") in found  # the back plate has a support face
    assert ("can_manipulate", "panda_hand", "separator") in found  # 6 cm wide: the hand opens 8 cm
    assert not any(c[0] == "can_insert_to" and c[1] == "front_plate" for c in found)
