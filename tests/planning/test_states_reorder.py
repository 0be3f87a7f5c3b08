"""Issue 31 item 3, measured on a held-out set (tests/planning/paraphrases_states_reorder.py) written before the
fix: results said only as states, and review feedback that moves steps, each in English, German and Chinese,
on the gearset and the Cranfield assembly. The planner must get at least 90 % of each list right in each
language; a failure names every case it missed."""

from __future__ import annotations

from collections import Counter
from functools import cache

import pytest

from planning.errors import PlanningError
from planning.interpret import interpret_offline, transcript_of
from planning.refine import refine_offline
from schemas import Domain, Fact, Language, Scene, Subtask, TaskPlan
from specs import load_domain, load_scene
from tests.planning.paraphrases import CG, CP, G1, G2
from tests.planning.paraphrases_cranfield import FRONT, LSP, PEN, SEP
from tests.planning.paraphrases_states_reorder import REORDERS, STATES, Step
from tests.planning.test_cranfield_narrations import feasibility_problems

LANGUAGES: tuple[Language, ...] = ("en", "de", "zh")
SCENES = ("gearset", "cranfield")
TARGET = 0.9
"""The share of each list, per language, the planner must get exactly right."""
LAST = {"gearset": "cover_plate", "cranfield": "front_plate"}
"""The part that closes each assembly: nothing goes on after it."""


@cache
def _scene(name: str) -> Scene:
    return load_scene(name)


@cache
def _domain(name: str) -> Domain:
    return load_domain(_scene(name).domain)


def _subtasks(steps: list[Step]) -> list[Subtask]:
    return [Subtask(skill=s, part=p, target=t) for s, p, t in steps]


def _triples(subtasks: object) -> list[Step]:
    return [(s.skill, s.part, s.target) for s in subtasks]  # type: ignore[attr-defined]


def _order_problems(steps: list[Subtask], scene_name: str) -> list[str]:
    """What the generic check leaves out: relations an action needs over its part or target ("engage" needs the
    target inserted on some shaft) achieved by an earlier step, and the closing part done last."""
    domain = _domain(scene_name)
    relations = {s.relation for s in domain.skills}
    achieved: set[Fact] = set()
    problems: list[str] = []
    for i, step in enumerate(steps):
        skill = domain.skill(step.skill)
        binding = {skill.part_param: step.part, skill.target_param: step.target}
        for atom in domain.action(skill.action).preconditions:
            if atom.predicate not in relations:
                continue
            wanted = [binding.get(a) for a in atom.args]
            if not any(
                f.predicate == atom.predicate and all(w is None or w == v for w, v in zip(wanted, f.args, strict=True))
                for f in achieved
            ):
                problems.append(f"step {i} {step}: needs {atom.predicate}{tuple(wanted)} earlier")
        achieved.add(Fact(predicate=skill.relation, args=(step.part, step.target)))
        if step.part == LAST[scene_name] and i != len(steps) - 1:
            problems.append(f"step {i} {step}: {step.part} closes the assembly, nothing goes on after it")
    return problems


def _problems(steps: list[Step], scene_name: str, *, ordered: bool = True) -> list[str]:
    subtasks = _subtasks(steps)
    found = feasibility_problems(subtasks, _scene(scene_name), _domain(scene_name))
    if not ordered:  # a plan under review may be in the wrong order: only what the scene allows at all counts
        found = [p for p in found if "precedence" not in p]
        return found
    return found + _order_problems(subtasks, scene_name)


def _plan_states(scene_name: str, language: Language, sentences: list[str]) -> list[Step] | str:
    try:
        plan = interpret_offline(transcript_of(sentences, language), _scene(scene_name), _domain(scene_name))
    except PlanningError as e:
        return f"PlanningError: {e}"
    return _triples(plan.subtasks)


def _refine(scene_name: str, language: Language, before: list[Step], feedback: str) -> list[Step] | str:
    plan = TaskPlan(subtasks=tuple(_subtasks(before)), language=language)
    try:
        refined = refine_offline(plan, feedback, None, _scene(scene_name), _domain(scene_name))
    except PlanningError as e:
        return f"PlanningError: {e}"
    return _triples(refined.subtasks)


def _report(misses: list[str], n: int, what: str, language: str) -> str:
    return f"{what} [{language}]: {n - len(misses)}/{n} right, target {TARGET:.0%}; misses:\n" + "\n".join(misses)


def test_each_list_has_enough_cases_per_language_and_scene() -> None:
    for name, cases in (("STATES", STATES), ("REORDERS", REORDERS)):
        languages = Counter(c[1] for c in cases)
        assert all(languages[lang] >= 8 for lang in LANGUAGES), (name, languages)
        assert {c[0] for c in cases} <= set(SCENES), name
    cranfield = Counter(c[1] for c in STATES if c[0] == "cranfield")
    assert all(cranfield[lang] >= 2 for lang in LANGUAGES), cranfield


def test_expected_state_steps_are_feasible_in_order() -> None:
    for scene_name, language, sentences, expected in STATES:
        assert language in LANGUAGES
        assert sentences and all(s.strip() for s in sentences), sentences
        assert expected, sentences
        assert _problems(expected, scene_name) == [], (language, sentences)


def test_reorders_move_feasible_steps_into_a_feasible_order() -> None:
    for scene_name, language, before, feedback, after in REORDERS:
        assert language in LANGUAGES and feedback.strip()
        assert _problems(before, scene_name, ordered=False) == [], (language, feedback)
        assert sorted(before) == sorted(after) and before != after, (language, feedback)  # a move, nothing else
        assert _problems(after, scene_name) == [], (language, feedback)


def test_the_order_check_is_not_vacuous() -> None:
    assert _problems([G2, CG], "gearset")  # the medium gear before the double gear is on its shaft
    assert _problems([CP, G1], "gearset")  # something after the cover plate
    assert _problems([LSP, SEP], "cranfield")  # the left spacer before the separator
    assert _problems([FRONT, PEN], "cranfield")
    assert _problems([G2, CG], "gearset", ordered=False) == []  # a wrong order is allowed before review


@pytest.mark.parametrize("language", LANGUAGES)
def test_results_said_as_states_are_planned(language: Language) -> None:
    cases = [c for c in STATES if c[1] == language]
    misses = []
    for scene_name, _, sentences, expected in cases:
        got = _plan_states(scene_name, language, sentences)
        if got != expected:
            misses.append(f"  {scene_name} {sentences!r}: expected {expected}, got {got}")
    assert (len(cases) - len(misses)) / len(cases) >= TARGET, _report(misses, len(cases), "STATES", language)


@pytest.mark.parametrize("language", LANGUAGES)
def test_feedback_that_moves_steps_is_applied(language: Language) -> None:
    cases = [c for c in REORDERS if c[1] == language]
    misses = []
    for scene_name, _, before, feedback, after in cases:
        got = _refine(scene_name, language, before, feedback)
        if got != after:
            misses.append(f"  {scene_name} {feedback!r} on {before}: expected {after}, got {got}")
    assert (len(cases) - len(misses)) / len(cases) >= TARGET, _report(misses, len(cases), "REORDERS", language)
