"""Semantic checks of loaded specs, beyond what the schemas can say.

Each check returns ``(loc, message)`` pairs; the loader turns the first into a
``SpecError`` pointing at the YAML line of ``loc``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from schemas import Assembly, Domain, Fact, PipelineSpec, Scene
from schemas.domain import Parameter
from specs.geometry import check_geometry
from specs.precedence import OBJECT_ID, check_precedence
from specs.words import check_verbs, check_words

Problem = tuple[tuple[str | int, ...], str]


def check_domain(domain: Domain) -> list[Problem]:
    """Unknown predicates, wrong arity, arguments that are neither parameters nor object ids, skills no action
    achieves, and precedence problems (:func:`specs.precedence.check_precedence`, cycles included).

    An argument that is no parameter is a constant, an object id; whether the scene has it is
    :func:`specs.precedence.check_constants`'s to say."""
    problems: list[Problem] = []
    known = {p.name: p for p in domain.predicates}
    for ai, action in enumerate(domain.actions):
        params = {p.name: p for p in action.params}
        for part in ("preconditions", "add", "delete"):
            for fi, atom in enumerate(getattr(action, part)):
                loc: tuple[str | int, ...] = ("actions", ai, part, fi)
                pred = known.get(atom.predicate)
                if pred is None:
                    problems.append(
                        (
                            loc,
                            f"action {action.name!r} uses unknown predicate {atom.predicate!r}; valid: {sorted(known)}",
                        )
                    )
                    continue
                if len(atom.args) != pred.arity:
                    problems.append((loc, f"{atom} has {len(atom.args)} arguments; {pred.name} takes {pred.arity}"))
                    continue
                for arg, slot in zip(atom.args, pred.params, strict=True):
                    if arg not in params and not OBJECT_ID.fullmatch(arg):
                        problems.append(
                            (
                                loc,
                                f"{atom}: {arg!r} is neither a parameter of {action.name!r} nor an object id; "
                                f"parameters: {sorted(params)}",
                            )
                        )
                    elif arg not in params:
                        continue  # a constant: checked against the scene
                    elif not set(params[arg].kinds) & set(slot.kinds):
                        problems.append(
                            (
                                loc,
                                f"{atom}: parameter {arg!r} is {list(params[arg].kinds)}, "
                                f"but {pred.name}.{slot.name} takes {list(slot.kinds)}",
                            )
                        )
                if part != "preconditions" and pred.category == "constraint":
                    problems.append((loc, f"{action.name!r} changes constraint {pred.name!r}; constraints are static"))
    actions = {a.name: a for a in domain.actions}
    for si, skill in enumerate(domain.skills):
        loc = ("skills", si)
        if skill.action not in actions:
            problems.append(
                (
                    (*loc, "action"),
                    f"skill {skill.name!r} names unknown action {skill.action!r}; valid: {sorted(actions)}",
                )
            )
            continue
        rel = known.get(skill.relation)
        if rel is None or rel.category != "relation":
            valid = sorted(domain.names("relation"))
            problems.append(
                ((*loc, "relation"), f"skill {skill.name!r}: {skill.relation!r} is not a relation; valid: {valid}")
            )
            continue
        achievers = [a.name for a in domain.actions if any(f.predicate == skill.relation for f in a.add)]
        if not achievers:
            problems.append(((*loc, "relation"), f"skill {skill.name!r}: no action achieves {skill.relation!r}"))
        elif not any(
            f.predicate == skill.relation and f.args == (skill.part_param, skill.target_param)
            for f in actions[skill.action].add
        ):
            problems.append(
                (
                    (*loc, "action"),
                    f"skill {skill.name!r}: action {skill.action!r} does not add "
                    f"{skill.relation}({skill.part_param}, {skill.target_param})",
                )
            )
    return problems + check_verbs(domain) + check_precedence(domain)


def check_scene(scene: Scene, domain: Domain) -> list[Problem]:
    """Facts over known predicates and objects of the right kinds; no alias shared by two objects."""
    problems: list[Problem] = []
    kinds = {o.id: o.kind for o in scene.objects}
    for oi, obj in enumerate(scene.objects):
        if obj.parent is not None and obj.parent not in kinds:
            problems.append(
                (
                    ("objects", oi, "parent"),
                    f"{obj.id!r} is mounted on unknown object {obj.parent!r}; objects: {sorted(kinds)}",
                )
            )
    problems += check_geometry(scene)
    problems += check_words(scene)
    if kinds[scene.robot] != "robot":
        problems.append((("robot",), f"robot {scene.robot!r} is a {kinds[scene.robot]}, not a robot"))
    for fi, fact in enumerate(scene.initial_state.facts):
        problems += _fact_problems(fact, ("initial_state", "facts", fi), domain, kinds, ("unary", "relation"))
    for fi, fact in enumerate(scene.constraints):
        problems += _fact_problems(fact, ("constraints", fi), domain, kinds, ("constraint",))
    seen: dict[tuple[str, str], str] = {}
    for oi, obj in enumerate(scene.objects):
        for lang, names in obj.aliases.items():
            for ni, name in enumerate(names):
                key = (lang, normalise_alias(name))
                other = seen.get(key)
                if other is not None and other != obj.id:
                    problems.append(
                        (
                            ("objects", oi, "aliases", lang, ni),
                            f"alias {name!r} ({lang}) names both {other!r} and {obj.id!r}",
                        )
                    )
                seen[key] = obj.id
    return problems


def check_assembly(assembly: Assembly, scene: Scene, domain: Domain) -> list[Problem]:
    """Each step names a known skill, a part, and a target of a kind the skill's relation takes."""
    problems: list[Problem] = []
    kinds = {o.id: o.kind for o in scene.objects}
    skills = {s.name: s for s in domain.skills}
    for si, step in enumerate(assembly.steps):
        loc = ("steps", si)
        skill = skills.get(step.skill)
        if skill is None:
            problems.append(((*loc, "skill"), f"unknown skill {step.skill!r}; valid: {sorted(skills)}"))
            continue
        relation = domain.predicate(skill.relation)
        for field, obj, slot in (("part", step.part, relation.params[0]), ("target", step.target, relation.params[1])):
            if obj not in kinds:
                problems.append(((*loc, field), f"unknown object {obj!r}; objects: {sorted(kinds)}"))
            elif kinds[obj] not in slot.kinds:
                valid = sorted(o for o, k in kinds.items() if k in slot.kinds)
                problems.append(
                    ((*loc, field), f"{obj!r} is a {kinds[obj]}; {step.skill} takes {slot.kinds} here, e.g. {valid}")
                )
    return problems


REQUIRED_STAGES = ("interpret", "synthesize", "match", "execute")
"""Stages every pipeline must name: the flows read their backend and review policy (decode, transcribe and
key frames have nothing to choose, so they may be left out)."""
MATCHERS = ("learned", "descriptor", "vlm", "manual")
"""The match stage's offline matchers (``matching.registry.MATCHERS``; specs may not import matching, so a
test keeps the two equal)."""
FIXED_BACKENDS: dict[str, tuple[str, ...]] = {
    "decode": ("offline",),
    "transcribe": ("offline", "faster-whisper-base"),
    "keyframes": ("offline",),
    "execute": ("offline",),
}
"""Stages with no choice of backend: what they may say (``offline``, the default, or the one they use)."""
_MODEL = re.compile(r"[A-Za-z0-9_.-]+/\S+")
"""A litellm model name: ``provider/model`` (``openai/gpt-4o``, ``ollama_chat/llama3.1``, ``openai/<name>``)."""
_MODEL_HINT = "a litellm model name PROVIDER/MODEL (e.g. openai/gpt-4o, ollama_chat/llama3.1)"


def check_pipeline(pipeline: PipelineSpec) -> list[Problem]:
    """No stage twice, every required stage there, every backend one its stage can run (the loader checks
    that its domain and scene load)."""
    problems: list[Problem] = []
    stage_names = [s.name for s in pipeline.stages]
    for i, stage_name in enumerate(stage_names):
        if stage_names.index(stage_name) != i:
            problems.append((("stages", i, "name"), f"stage {stage_name!r} appears twice"))
    missing = [name for name in REQUIRED_STAGES if name not in stage_names]
    if missing:
        problems.append(
            (("stages",), f"no {', '.join(map(repr, missing))} stage; every pipeline names {list(REQUIRED_STAGES)}")
        )
    for i, stage in enumerate(pipeline.stages):
        if not backend_ok(stage.name, stage.backend):
            valid = backend_choices(stage.name)
            what = (
                f"unknown backend {stage.backend!r} for stage {stage.name}"
                if "backend" in stage.model_fields_set
                else f"stage {stage.name} needs a backend (the default, {stage.backend!r}, is not one it has)"
            )
            problems.append((("stages", i, "backend"), f"{what}; valid: {valid}"))
    return problems


def backend_ok(stage: str, backend: str) -> bool:
    """Whether ``stage`` can run ``backend``."""
    if stage in FIXED_BACKENDS:
        return backend in FIXED_BACKENDS[stage]
    if stage == "match":
        return backend in MATCHERS or _MODEL.fullmatch(backend) is not None
    local = backend.removeprefix("local:")
    return backend == "offline" or _MODEL.fullmatch(backend) is not None or (local != backend and bool(local))


def backend_choices(stage: str) -> str:
    """The backends ``stage`` can run, in words, for error messages."""
    if stage in FIXED_BACKENDS:
        return ", ".join(map(repr, FIXED_BACKENDS[stage]))
    if stage == "match":
        return f"{', '.join(map(repr, MATCHERS))}, or {_MODEL_HINT}"
    return f"'offline', {_MODEL_HINT}, or local:PATH.gguf / local:smollm2"


def normalise_alias(name: str) -> str:
    """Case- and space-insensitive form of an alias, used to find shared aliases."""
    return " ".join(name.casefold().replace("-", " ").split())


def _fact_problems(
    fact: Fact, loc: tuple[str | int, ...], domain: Domain, kinds: Mapping[str, str], categories: tuple[str, ...]
) -> list[Problem]:
    valid = sorted(p.name for p in domain.predicates if p.category in categories)
    try:
        pred = domain.predicate(fact.predicate)
    except KeyError:
        return [(loc, f"unknown predicate {fact.predicate!r}; valid here: {valid}")]
    if pred.category not in categories:
        return [(loc, f"{pred.name!r} is a {pred.category} predicate; valid here: {valid}")]
    if len(fact.args) != pred.arity:
        return [(loc, f"{fact} has {len(fact.args)} arguments; {pred.name} takes {pred.arity}")]
    out: list[Problem] = []
    for arg, slot in zip(fact.args, pred.params, strict=True):
        out += _arg_problems(fact, arg, slot, kinds, loc)
    return out


def _arg_problems(
    fact: Fact, arg: str, slot: Parameter, kinds: Mapping[str, str], loc: tuple[str | int, ...]
) -> list[Problem]:
    if arg not in kinds:
        return [(loc, f"{fact}: unknown object {arg!r}; objects: {sorted(kinds)}")]
    if kinds[arg] not in slot.kinds:
        return [(loc, f"{fact}: {arg!r} is a {kinds[arg]}, {fact.predicate}.{slot.name} takes {list(slot.kinds)}")]
    return []
