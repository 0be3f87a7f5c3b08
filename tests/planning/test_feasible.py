"""The feasibility check of drafted plans (:mod:`planning.feasible`) on the shipped gearset scene and
domain: forbidden, reused, undoable and out-of-order steps are dropped, replaced or moved with a
diagnostic; nothing plannable left is a :class:`PlanningError` that lists them; feasible plans pass
unchanged. Also the model backend's draft hook and the refine stage."""

from __future__ import annotations

import json

import pytest

from bt.synthesize import synthesize_plan
from llm import Recorded
from planning.errors import PlanningError
from planning.feasible import make_feasible, repair
from planning.interpret import infer_constraints, transcript_of
from planning.model import ModelBackend, answer_json
from schemas import Domain, Scene, Subtask, TaskPlan, Transcript
from schemas.task import TaskDiagnostic
from specs import load_assembly


def _steps(*triples: str) -> tuple[Subtask, ...]:
    return tuple(Subtask(skill=s, part=p, target=t) for s, p, t in (x.split() for x in triples))


def _draft(*triples: str) -> TaskPlan:
    return TaskPlan(subtasks=_steps(*triples), language="en", source="test")


def _answer(*triples: str) -> str:
    return json.dumps({"subtasks": [s.model_dump() for s in _steps(*triples)], "constraints": []})


def _synthesizes(plan: TaskPlan, scene: Scene, domain: Domain) -> None:
    synthesize_plan(plan, domain, scene)  # raises BTError on anything synthesis cannot build


@pytest.mark.parametrize("name", ["gearset_1", "gearset_3", "gearset_5"])
def test_a_feasible_plan_comes_back_unchanged(scene: Scene, domain: Domain, name: str) -> None:
    steps = load_assembly(name).steps
    plan = TaskPlan(subtasks=steps, constraints=infer_constraints(steps, scene, domain), source="offline")
    assert make_feasible(plan, scene, domain) is plan


def test_a_forbidden_subtask_is_replaced_by_the_nearest_feasible_reading(scene: Scene, domain: Domain) -> None:
    draft = _draft("insert gear1 shaft1", "place cover_plate shaft1")
    plan = make_feasible(draft, scene, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1", "place cover_plate base_plate")
    (d,) = plan.diagnostics
    assert (d.kind, d.step, d.action, d.position) == ("forbidden", 2, "replaced", 2)
    assert d.subtask == draft.subtasks[1] and d.replacement == plan.subtasks[1]
    assert "can_place_on(cover_plate, shaft1)" in d.reason and "place cover_plate base_plate" in d.reason
    assert "can_place_on(cover_plate, base_plate)" in {str(c) for c in plan.constraints}  # C follows the steps
    assert plan.source == "test" and plan.language == "en"
    _synthesizes(plan, scene, domain)
    assert make_feasible(plan, scene, domain) is plan  # idempotent: a repaired plan needs nothing more


def test_the_brief_example_engage_gear1_onto_the_cover_plate(scene: Scene, domain: Domain) -> None:
    plan = make_feasible(_draft("engage gear1 cover_plate"), scene, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1")
    assert (
        plan.diagnostics[0].kind == "forbidden" and "can_engage_with(gear1, cover_plate)" in plan.diagnostics[0].reason
    )


def test_a_replacement_does_not_stack_a_second_part_onto_a_filled_target(scene: Scene, domain: Domain) -> None:
    # gear2 may go onto shaft2 or onto the double gear; shaft2 already holds the double gear
    plan = make_feasible(_draft("insert compound_gear shaft2", "insert gear2 shaft3"), scene, domain)
    assert plan.subtasks[1] == Subtask(skill="engage", part="gear2", target="compound_gear")
    alone = make_feasible(_draft("insert gear2 shaft3"), scene, domain)
    assert alone.subtasks == _steps("insert gear2 shaft2")  # the same skill, when nothing is in the way


def test_a_forbidden_step_whose_part_a_feasible_step_uses_is_dropped(scene: Scene, domain: Domain) -> None:
    draft = _draft("place cover_plate shaft1", "insert gear1 shaft1", "place cover_plate base_plate")
    plan = make_feasible(draft, scene, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1", "place cover_plate base_plate")
    (d,) = plan.diagnostics
    assert (d.kind, d.step, d.action, d.position, d.replacement) == ("forbidden", 1, "dropped", None, None)
    assert "step 3 (place cover_plate base_plate) uses cover_plate" in d.reason


def test_a_part_used_twice_keeps_its_first_feasible_use(scene: Scene, domain: Domain) -> None:
    draft = _draft("insert gear1 shaft1", "insert gear3 shaft3", "insert gear1 shaft1", "place gear3 base_plate")
    plan = make_feasible(draft, scene, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1", "insert gear3 shaft3")
    repeat, other = plan.diagnostics
    assert (repeat.kind, repeat.step, repeat.action) == ("part_reused", 3, "dropped")
    assert "repeats step 1 (insert gear1 shaft1)" in repeat.reason
    assert (other.step, other.action) == (4, "dropped") and "step 2 (insert gear3 shaft3) uses gear3" in other.reason


def test_a_step_outside_the_domain_is_dropped_and_a_wrong_target_kind_replaced(scene: Scene, domain: Domain) -> None:
    draft = _draft("screw gear1 shaft1", "insert bolt shaft2", "insert gear3 gear2")
    plan = make_feasible(draft, scene, domain)
    assert plan.subtasks == _steps("insert gear3 shaft3")
    verb, part, target = plan.diagnostics
    assert {d.kind for d in plan.diagnostics} == {"no_skill"}
    # a skill the domain lacks is never read as another step
    assert (
        verb.action == "dropped"
        and "no skill 'screw'" in verb.reason
        and "['engage', 'insert', 'place']" in verb.reason
    )
    assert part.action == "dropped" and "'bolt' is no movable part" in part.reason and "gear1" in part.reason
    assert (target.action, target.position) == (
        "replaced",
        1,
    ) and "'gear2' is no target insert can take" in target.reason
    _synthesizes(plan, scene, domain)


def test_a_step_backchaining_cannot_reach_is_dropped(scene: Scene, domain: Domain) -> None:
    # the scene allows inserting gear3 onto shaft3, but (in this variant) no gripper can grasp gear3
    no_grip = scene.model_copy(
        update={
            "constraints": tuple(c for c in scene.constraints if str(c) != "can_manipulate(parallel_gripper, gear3)")
        }
    )
    plan = make_feasible(_draft("insert gear1 shaft1", "insert gear3 shaft3"), no_grip, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1")
    (d,) = plan.diagnostics
    assert (d.kind, d.step, d.action) == ("no_skill", 2, "dropped")
    assert "from ω_1" in d.reason and "can_manipulate" in d.reason


def test_a_step_that_needs_a_later_one_is_reordered(scene: Scene, domain: Domain) -> None:
    draft = _draft(
        "insert gear1 shaft1", "engage gear2 compound_gear", "insert gear3 shaft3",
        "insert compound_gear shaft2", "place cover_plate base_plate",
    )  # fmt: skip
    plan = make_feasible(draft, scene, domain)
    assert plan.subtasks == load_assembly("gearset_5").steps[:2] + _steps(
        "engage gear2 compound_gear", "insert gear3 shaft3", "place cover_plate base_plate"
    )  # only the double gear moved: every other step keeps its narrated place
    (d,) = plan.diagnostics
    assert (d.kind, d.step, d.action, d.position) == ("order", 4, "moved", 2)
    assert "step 2 (engage gear2 compound_gear) needs is_inserted_to(compound_gear, ?)" in d.reason
    _synthesizes(plan, scene, domain)


def test_a_relation_no_step_achieves_is_kept_and_diagnosed(scene: Scene, domain: Domain) -> None:
    plan = make_feasible(_draft("engage gear2 compound_gear"), scene, domain)
    assert plan.subtasks == _steps("engage gear2 compound_gear")
    (d,) = plan.diagnostics
    assert (d.kind, d.action, d.position) == ("implicit", "kept", 1)
    assert "its subtree will achieve that first" in d.reason
    assert make_feasible(plan, scene, domain) is plan  # the note is not added twice


def test_nothing_plannable_left_is_a_planning_error_with_the_diagnostics(scene: Scene, domain: Domain) -> None:
    with pytest.raises(PlanningError) as info:
        make_feasible(_draft("insert bolt shaft1", "self_destruct operator panda"), scene, domain)
    message = str(info.value)
    assert message.startswith("no plannable step is left of the 2-step draft from test for scene 'gearset'")
    assert "step 1 (insert bolt shaft1): dropped [no_skill]: 'bolt' is no movable part" in message
    assert "step 2 (self_destruct operator panda): dropped" in message
    assert "parts: ['gear1', 'compound_gear', 'gear2', 'gear3', 'cover_plate']" in message
    assert "\n" not in message


def test_diagnostics_are_part_of_the_stored_plan(scene: Scene, domain: Domain) -> None:
    plan = make_feasible(_draft("insert gear1 shaft1", "place cover_plate shaft1"), scene, domain)
    again = TaskPlan.model_validate_json(plan.model_dump_json())
    assert again == plan and isinstance(again.diagnostics[0], TaskDiagnostic)
    assert str(again.diagnostics[0]).startswith(
        "step 2 (place cover_plate shaft1): replaced by place cover_plate base_plate"
    )


def test_repair_lists_what_make_feasible_would_change(scene: Scene, domain: Domain) -> None:
    subtasks, found = repair(_steps("insert gear1 shaft2"), scene, domain)
    assert subtasks == _steps("insert gear1 shaft1") and [d.action for d in found] == ["replaced"]


# -- the model path: an answer that never passes validation becomes a draft for the check -----------


def _backend(*answers: str, accept_draft: bool) -> tuple[ModelBackend, Recorded]:
    recorded = Recorded(list(answers))
    options = {"completion": recorded, "sleep": lambda s: None}
    return ModelBackend("openai/gpt-4o", options=options, accept_draft=accept_draft), recorded


def _transcript() -> Transcript:
    return transcript_of(["Insert the large gear onto the left shaft.", "Engage the small gear with the cover."], "en")


def test_a_model_that_insists_on_a_forbidden_subtask_gives_a_draft_that_is_repaired(
    scene: Scene, domain: Domain
) -> None:
    forbidden = _answer("insert gear1 shaft1", "engage gear3 cover_plate")
    backend, recorded = _backend(forbidden, forbidden, forbidden, accept_draft=True)
    draft = backend.interpret(_transcript(), scene, domain)
    assert len(recorded.calls) == 3  # it was asked again with the diagnostics first
    assert "forbid" in recorded.calls[1]["messages"][-1]["content"]
    assert draft.subtasks == _steps("insert gear1 shaft1", "engage gear3 cover_plate") and not draft.diagnostics
    plan = make_feasible(draft, scene, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1", "insert gear3 shaft3")
    assert plan.source == "openai/gpt-4o" and plan.diagnostics[0].kind == "forbidden"


def test_a_model_answer_fixed_on_retry_is_no_draft(scene: Scene, domain: Domain) -> None:
    fixed = answer_json(_steps("insert gear3 shaft3"))
    backend, recorded = _backend(_answer("engage gear3 cover_plate"), fixed, accept_draft=True)
    plan = backend.interpret(_transcript(), scene, domain)
    assert plan.subtasks == _steps("insert gear3 shaft3") and len(recorded.calls) == 2


def test_without_accept_draft_the_backend_still_refuses(scene: Scene, domain: Domain) -> None:
    forbidden = _answer("engage gear3 cover_plate")
    backend, _ = _backend(forbidden, forbidden, forbidden, accept_draft=False)
    with pytest.raises(PlanningError, match="gave no valid answer in 3 attempts"):
        backend.interpret(_transcript(), scene, domain)


def test_an_unparseable_answer_is_no_draft(scene: Scene, domain: Domain) -> None:
    backend, _ = _backend("no JSON here", "{}", json.dumps({"subtasks": []}), accept_draft=True)
    with pytest.raises(PlanningError, match="gave no valid answer in 3 attempts"):
        backend.interpret(_transcript(), scene, domain)


def test_a_model_refinement_that_asks_for_a_forbidden_step_is_repaired(scene: Scene, domain: Domain) -> None:
    wrong = _answer("insert gear1 shaft1", "insert gear1 shaft2")
    backend, _ = _backend(wrong, wrong, wrong, accept_draft=True)
    refined = backend.refine(_draft("insert gear1 shaft1"), "add gear one on the middle shaft", scene, domain)
    plan = make_feasible(refined, scene, domain)
    assert plan.subtasks == _steps("insert gear1 shaft1") and plan.source == "openai/gpt-4o+refined"
    assert plan.diagnostics[0].step == 2 and plan.diagnostics[0].action == "dropped"


def test_a_models_draft_is_checked_against_what_the_video_shows(
    scene: Scene, domain: Domain, monkeypatch: pytest.MonkeyPatch
) -> None:
    import litellm

    from schemas.evidence import Movement, VisualEvidence
    from tasks.interpret import interpret_stage

    answered = litellm.completion  # the live call, answered by litellm's own mock_response
    said = answer_json(_steps("insert gear1 shaft1"))
    monkeypatch.setattr(litellm, "completion", lambda **kw: answered(**kw, mock_response=said))
    transcript = transcript_of(["Insert the large gear onto the left shaft."], "en")
    seen = VisualEvidence(movements=(Movement(start_s=0.6, end_s=2.8, part="gear3", target="shaft3", confidence=0.9),))
    by_model = interpret_stage.fn(transcript, backend="openai/gpt-4o", evidence=seen)
    offline = interpret_stage.fn(transcript, evidence=seen)
    assert by_model.subtasks == offline.subtasks == _steps("insert gear3 shaft3")  # the video, not the words
    assert [d.kind for d in by_model.diagnostics] == [d.kind for d in offline.diagnostics] == ["contradicted", "shown"]
