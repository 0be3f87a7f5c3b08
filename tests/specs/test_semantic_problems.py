"""Each semantic check of a spec names the field it is about and says what is wrong and what is valid.

The loader turns a problem's field path into the YAML line it points at, so a wrong path sends the reader
to the wrong line; the message is all ``specs check`` prints. Found missing by ``make mutants``
(``specs/semantics.py``): most checks were only tested for firing at all.
"""

from __future__ import annotations

import pytest

from schemas import Domain, Fact, Scene
from schemas.domain import ActionDef, SkillDef
from specs import load_assembly, load_pipeline
from specs.semantics import (
    MATCHERS,
    check_assembly,
    check_domain,
    check_pipeline,
    check_scene,
    normalise_alias,
)


def _objects(scene: Scene) -> list[str]:
    return sorted(o.id for o in scene.objects)


def _index(scene: Scene, oid: str) -> int:
    return next(i for i, o in enumerate(scene.objects) if o.id == oid)


def test_the_shipped_specs_have_no_problems(domain: Domain, scene: Scene) -> None:
    assert check_domain(domain) == []
    assert check_scene(scene, domain) == []
    assert check_assembly(load_assembly("gearset_1"), scene, domain) == []
    assert check_pipeline(load_pipeline()) == []


def test_scene_problems_point_at_their_field(domain: Domain, scene: Scene) -> None:
    shaft = _index(scene, "shaft1")
    objects = list(scene.objects)
    objects[shaft] = objects[shaft].model_copy(update={"parent": "nowhere"})
    broken = scene.model_copy(update={"objects": tuple(objects), "robot": "gear1"})
    problems = check_scene(broken, domain)
    assert (
        ("objects", shaft, "parent"),
        f"'shaft1' is mounted on unknown object 'nowhere'; objects: {_objects(scene)}",
    ) in problems
    assert (("robot",), "robot 'gear1' is a part, not a robot") in problems


def test_fact_problems_of_the_initial_state_and_the_constraints(domain: Domain, scene: Scene) -> None:
    facts = [Fact.parse(f) for f in ("flies(gear1)", "can_manipulate(wide_gripper, gear1)", "is_empty(gear1, gear2)")]
    facts += [Fact.parse("is_placed_on(ghost, base_plate)"), Fact.parse("is_inserted_to(gear1, gear2)")]
    constraints = [*scene.constraints, Fact.parse("is_empty(wide_gripper)")]
    broken = scene.model_copy(
        update={
            "initial_state": scene.initial_state.model_copy(update={"facts": tuple(facts)}),
            "constraints": tuple(constraints),
        }
    )
    state = sorted(p.name for p in domain.predicates if p.category in ("unary", "relation"))
    static = sorted(p.name for p in domain.predicates if p.category == "constraint")
    problems = [p for p in check_scene(broken, domain) if p[0][0] in ("initial_state", "constraints")]
    assert problems == [
        (("initial_state", "facts", 0), f"unknown predicate 'flies'; valid here: {state}"),
        (("initial_state", "facts", 1), f"'can_manipulate' is a constraint predicate; valid here: {state}"),
        (("initial_state", "facts", 2), "is_empty(gear1, gear2) has 2 arguments; is_empty takes 1"),
        (
            ("initial_state", "facts", 3),
            f"is_placed_on(ghost, base_plate): unknown object 'ghost'; objects: {_objects(scene)}",
        ),
        (
            ("initial_state", "facts", 4),
            "is_inserted_to(gear1, gear2): 'gear2' is a part, is_inserted_to.target takes ['fixed']",
        ),
        (("constraints", len(constraints) - 1), f"'is_empty' is a unary predicate; valid here: {static}"),
    ]


def test_an_alias_two_objects_share_is_found_whatever_its_case_spaces_and_hyphens(domain: Domain, scene: Scene) -> None:
    assert normalise_alias("  Big-Gear  wheel ") == "big gear wheel"
    gear2, gear3 = _index(scene, "gear2"), _index(scene, "gear3")
    objects = list(scene.objects)
    mine = {**objects[gear2].aliases, "en": (*objects[gear2].aliases["en"], "Spare-Gear", "spare gear")}
    objects[gear2] = objects[gear2].model_copy(update={"aliases": mine})  # twice on one object is no clash
    theirs = {**objects[gear3].aliases, "en": ("SPARE  gear", *objects[gear3].aliases["en"])}
    objects[gear3] = objects[gear3].model_copy(update={"aliases": theirs})
    assert check_scene(scene.model_copy(update={"objects": tuple(objects)}), domain) == [
        (("objects", gear3, "aliases", "en", 0), "alias 'SPARE  gear' (en) names both 'gear2' and 'gear3'")
    ]


def test_assembly_problems_point_at_the_step_and_field(domain: Domain, scene: Scene) -> None:
    assembly = load_assembly("gearset_1")
    steps = list(assembly.steps)
    steps = [
        steps[0].model_copy(update={"skill": "weld"}),
        steps[0].model_copy(update={"part": "ghost"}),
        steps[0].model_copy(update={"target": "gear2"}),
    ]
    skills = sorted(s.name for s in domain.skills)
    relation = domain.predicate(next(s.relation for s in domain.skills if s.name == steps[2].skill))
    kinds = {o.id: o.kind for o in scene.objects}
    valid = sorted(o for o, k in kinds.items() if k in relation.params[1].kinds)
    assert check_assembly(assembly.model_copy(update={"steps": tuple(steps)}), scene, domain) == [
        (("steps", 0, "skill"), f"unknown skill 'weld'; valid: {skills}"),
        (("steps", 1, "part"), f"unknown object 'ghost'; objects: {_objects(scene)}"),
        (
            ("steps", 2, "target"),
            f"'gear2' is a part; {steps[2].skill} takes {relation.params[1].kinds} here, e.g. {valid}",
        ),
    ]


def test_pipeline_problems_point_at_the_stage() -> None:
    pipeline = load_pipeline()
    stages = [s for s in pipeline.stages if s.name not in ("match", "execute")]
    twice = next(s for s in stages if s.name == "interpret")
    broken = pipeline.model_copy(update={"stages": (*stages, twice)})
    assert check_pipeline(broken) == [
        (("stages", len(stages), "name"), "stage 'interpret' appears twice"),
        (
            ("stages",),
            "no 'match', 'execute' stage; every pipeline names ['interpret', 'synthesize', 'match', 'execute']",
        ),
    ]


@pytest.mark.parametrize(
    ("stage", "backend", "valid"),
    [
        ("transcribe", "whisper-large", "'offline', 'faster-whisper-base'"),
        ("match", "offline", ", ".join(map(repr, MATCHERS)) + ", or a litellm model name PROVIDER/MODEL"),
        ("interpret", "offlne", "'offline', a litellm model name PROVIDER/MODEL"),
    ],
)
def test_a_backend_its_stage_cannot_run_says_what_it_can(stage: str, backend: str, valid: str) -> None:
    pipeline = load_pipeline()
    i = next(i for i, s in enumerate(pipeline.stages) if s.name == stage)
    stages = list(pipeline.stages)
    stages[i] = stages[i].model_copy(update={"backend": backend})
    stages[i].model_fields_set.add("backend")
    [(loc, message)] = check_pipeline(pipeline.model_copy(update={"stages": tuple(stages)}))
    assert loc == ("stages", i, "backend")
    assert message.startswith(f"unknown backend {backend!r} for stage {stage}; valid: {valid}")


def _with(domain: Domain, field: str, name: str, **update: object) -> Domain:
    """``domain`` with its action or skill (``field``) ``name`` changed."""
    items = tuple(x.model_copy(update=update) if x.name == name else x for x in getattr(domain, field))
    return domain.model_copy(update={field: items})


def test_domain_problems_point_at_the_action_effect(domain: Domain) -> None:
    i = next(i for i, a in enumerate(domain.actions) if a.name == "pick_up")
    action: ActionDef = domain.actions[i]
    pre = (
        Fact.parse("flies(part)"),
        Fact.parse("is_empty(tool, part)"),
        Fact.parse("is_empty(Tool)"),
        Fact.parse("is_empty(part)"),
        Fact.parse("is_empty(wide_gripper)"),  # a constant: the scene's to check
        Fact.parse("can_manipulate(wide_gripper, robot)"),  # a constant, then a parameter of the wrong kind
    )
    problems = check_domain(_with(domain, "actions", "pick_up", preconditions=pre))
    params = sorted(p.name for p in action.params)
    assert problems == [
        (
            ("actions", i, "preconditions", 0),
            f"action 'pick_up' uses unknown predicate 'flies'; valid: {sorted(p.name for p in domain.predicates)}",
        ),
        (("actions", i, "preconditions", 1), "is_empty(tool, part) has 2 arguments; is_empty takes 1"),
        (
            ("actions", i, "preconditions", 2),
            f"is_empty(Tool): 'Tool' is neither a parameter of 'pick_up' nor an object id; parameters: {params}",
        ),
        (
            ("actions", i, "preconditions", 3),
            "is_empty(part): parameter 'part' is ['part'], but is_empty.tool takes ['tool']",
        ),
        (
            ("actions", i, "preconditions", 5),
            "can_manipulate(wide_gripper, robot): parameter 'robot' is ['robot'], "
            "but can_manipulate.part takes ['part']",
        ),
    ]


def test_skill_problems_point_at_the_skill(domain: Domain) -> None:
    si = next(i for i, s in enumerate(domain.skills) if s.name == "insert")
    skill: SkillDef = domain.skills[si]
    actions = sorted(a.name for a in domain.actions)
    relations = sorted(domain.names("relation"))
    last = len(domain.skills) - 1
    assert si != last
    for update in ({"action": "weld"}, {"relation": "flies"}):  # the first skill's problem hides no later one
        also = _with(domain, "skills", domain.skills[last].name, relation="can_insert_to")
        assert check_domain(_with(also, "skills", "insert", **update))[-1] == (
            ("skills", last, "relation"),
            f"skill {domain.skills[last].name!r}: 'can_insert_to' is not a relation; valid: {relations}",
        )
    assert check_domain(_with(domain, "skills", "insert", action="weld")) == [
        (("skills", si, "action"), f"skill 'insert' names unknown action 'weld'; valid: {actions}")
    ]
    for relation in ("can_insert_to", "flies"):
        assert check_domain(_with(domain, "skills", "insert", relation=relation)) == [
            (("skills", si, "relation"), f"skill 'insert': {relation!r} is not a relation; valid: {relations}")
        ]
    assert check_domain(_with(domain, "skills", "insert", relation="hold")) == [
        (("skills", si, "action"), "skill 'insert': action 'insert' does not add hold(part, target)")
    ]
    assert check_domain(_with(domain, "skills", "insert", part_param="target", target_param="part")) == [
        (("skills", si, "action"), f"skill 'insert': action {skill.action!r} does not add is_inserted_to(target, part)")
    ]
    nobody = tuple(
        a.model_copy(update={"add": tuple(f for f in a.add if f.predicate != "is_inserted_to")}) for a in domain.actions
    )
    assert (
        ("skills", si, "relation"),
        "skill 'insert': no action achieves 'is_inserted_to'",
    ) in check_domain(domain.model_copy(update={"actions": nobody}))
