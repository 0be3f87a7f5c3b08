"""Stage A offline: the transcript (and optional visual evidence) → subtasks τ_i and constraints C.

Sentences become step drafts (:mod:`planning.parse`); each draft is decoded into the
``(skill, part, target)`` that best fits what was said, the scene's static constraints
(``can_insert_to`` …: a triple the scene forbids needs overwhelming evidence), and the plan as a
whole (a part is used once; a shaft holds one part unless a gear is stacked on a gear). The
decoding is exact over all drafts, so a late, clear step can free an early, vague one. A place given
relative to a part ("the shaft next to the big gear") is measured from where the plan put that part,
so the decoding runs again until the plan it measures from is the plan it yields.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from planning.errors import PlanningError
from planning.events import events
from planning.evidence import NOT_SEEN, PART_WEIGHT, TARGET_WEIGHT
from planning.grounding import Grounding, Profile, build, relate, score
from planning.mention import Mention
from planning.parse import Sentence, StepDraft, drafts, referent
from planning.places import fold
from planning.text import Token, tokenize
from planning.vocabulary import Vocabulary
from schemas import Constraint, Domain, KeyFrame, Language, Scene, Subtask, TaskPlan, Transcript
from schemas.evidence import VisualEvidence
from schemas.features import GearMeshFeature
from schemas.scene import GripperGeometry, SceneObject
from schemas.shapes import bounds

FEASIBLE = 4.0
"""Weight of the scene's static constraints against the narration's words."""
VERB = 1.0
PRONOUN = 0.8
STACK_ON_PLACED = 0.5
VIA_PART = 0.5
"""How much less a place named by a part sitting there fits than the place named itself."""
SHAFT_TAKEN = -1.0
CANDIDATES = 12
CLEAR = 1.5
"""How far the best-fitting part must lead the next one (a whole modifier) for a phrase to name it clearly."""
PART_GAP = 1.0
"""Extra weight on how far a part falls behind the best-fitting one: a step whose named part is taken
elsewhere is dropped rather than given some other part."""


@dataclass(frozen=True)
class Choice:
    """A scored candidate subtask for one draft."""

    score: float
    subtask: Subtask


def sentences_of(transcript: Transcript, vocab: Vocabulary) -> list[Sentence]:
    """The transcript's sentences with their events and interpolated times, read with the scene's vocabulary."""
    out: list[Sentence] = []
    language = transcript.language
    for seg in transcript.segments:
        tokens = tokenize(seg.text, language, vocab)
        groups: list[list[Token]] = [[]]
        for tok in tokens:
            groups[-1].append(tok)
            if tok.sentence_end:
                groups.append([])
        total = max(len(tokens), 1)
        done = 0
        for group in groups:
            if not group:
                continue
            t0 = seg.start + (seg.end - seg.start) * done / total
            done += len(group)
            t1 = seg.start + (seg.end - seg.start) * done / total
            sep = "" if language == "zh" else " "
            text = sep.join(t.text for t in group)
            out.append(Sentence(tuple(fold(events(group, language), language)), t0, t1, text, language))
    return out


def candidates(
    draft: StepDraft,
    grounding: Grounding,
    evidence: VisualEvidence | None = None,
    limit: int = CANDIDATES,
    where: Mapping[str, str] | None = None,
) -> list[Choice]:
    """All subtasks a draft could mean, best first (the top ``limit``); ``where`` says where the steps
    before it put each part (for places given relative to a part)."""
    seen = evidence.near(draft.start_s, draft.end_s) if evidence is not None else ()
    moved = seen[0] if seen else None
    moved_ever = evidence.moved_parts() if evidence is not None else frozenset()
    out: list[Choice] = []
    best_ps = max((score(draft.part, p) for p in grounding.parts()), default=0.0)
    # a part only heard as a sound-alike ("median" → mini) names nothing for sure
    named = referent(grounding, draft.part) if draft.part is not None and not draft.part.fuzzy else None
    clear = named is not None and _margin(draft, grounding) >= CLEAR
    for skill in grounding.skills:
        for part in grounding.parts():
            ps = score(draft.part, part) * (PRONOUN if draft.part_from_pronoun else 1.0)
            ps += PART_GAP * (score(draft.part, part) - best_ps)
            if moved is not None and moved.part == part.id:
                ps += PART_WEIGHT * moved.confidence
            if moved_ever and part.id not in moved_ever:
                ps -= NOT_SEEN
            for target in grounding.targets(skill):
                if target.id == part.id:
                    continue
                feasible = (skill, part.id, target.id) in grounding.feasible
                seen_moving = moved is not None and moved.part == part.id
                if not feasible and named != part and not seen_moving:
                    continue  # the scene forbids it: only a phrase naming this very part may ask for it
                if clear and named != part:
                    # "und jetzt der Deckel" again: a phrase that clearly names a part is never another, not even
                    # one the video shows moving then: that is a disagreement for planning.shown to flag, not to hide
                    continue
                s = ps + _target_score(draft, target, grounding, where) + relate(draft.target, target, grounding, where)
                s += VERB if skill in draft.verbs else 0.0
                s += FEASIBLE if feasible else 0.0
                if moved is not None and moved.part == part.id and moved.target == target.id:
                    s += TARGET_WEIGHT * moved.confidence
                out.append(Choice(s, Subtask(skill=skill, part=part.id, target=target.id)))
    out.sort(key=lambda c: (-c.score, c.subtask.skill, c.subtask.part, c.subtask.target))
    return out[:limit]


def _target_score(draft: StepDraft, target: Profile, grounding: Grounding, where: Mapping[str, str] | None) -> float:
    """How well the place phrase names ``target``; a fixed object also by a part the steps before put on it
    ("the spacer on top of the washer": onto the washer's peg), a little less than when named itself."""
    direct = score(draft.target, target)
    if target.kind != "fixed" or not where or draft.target is None:
        return direct
    below = [score(draft.target, grounding.profile(p)) for p, at in where.items() if at == target.id]
    return max([direct, *(b - VIA_PART for b in below)])


def _margin(draft: StepDraft, grounding: Grounding) -> float:
    """How far the part phrase's best-fitting part leads the next one."""
    ranked = sorted((score(draft.part, p) for p in grounding.parts()), reverse=True)
    return ranked[0] - ranked[1] if len(ranked) > 1 else ranked[0] if ranked else 0.0


def decode(
    choices: Sequence[Sequence[Choice]], grounding: Grounding, fixed: Sequence[Subtask | None] = ()
) -> list[Subtask | None]:
    """The best joint assignment: one subtask (or none) per draft, each part used once.

    ``fixed[i]`` pins draft ``i`` to a subtask (refinement keeps what the reviewer did not question).
    """
    kinds = {p.id: p.kind for p in grounding.profiles}
    # a skill that may also aim at a movable part (placing) stacks things; one aimed only at fixed objects
    # (insertion) rarely puts two parts on one
    stacking = {skill for skill, target_kinds in grounding.target_kinds if "part" in target_kinds}
    memo: dict[tuple[int, frozenset[str], frozenset[str]], tuple[float, tuple[Subtask | None, ...]]] = {}

    def bonus(st: Subtask, used: frozenset[str], taken: frozenset[str]) -> float:
        b = STACK_ON_PLACED if kinds.get(st.target) == "part" and st.target in used else 0.0
        if kinds.get(st.target) == "fixed" and st.target in taken and st.skill not in stacking:
            b += SHAFT_TAKEN
        return b

    def best(i: int, used: frozenset[str], taken: frozenset[str]) -> tuple[float, tuple[Subtask | None, ...]]:
        if i == len(choices):
            return 0.0, ()
        key = (i, used, taken)
        if key in memo:
            return memo[key]
        pin = fixed[i] if i < len(fixed) else None
        options: list[tuple[float, Subtask | None]] = []
        if pin is not None:
            options.append((100.0, pin))
        else:
            options.append((0.0, None))
            options += [(c.score, c.subtask) for c in choices[i]]
        result: tuple[float, tuple[Subtask | None, ...]] = (-1e9, ())
        for s, st in options:
            if st is not None and st.part in used:
                continue
            if st is None:
                rest = best(i + 1, used, taken)
                total = s + rest[0]
                picked: tuple[Subtask | None, ...] = (None, *rest[1])
            else:
                extra = bonus(st, used, taken)
                new_taken = taken | {st.target} if kinds.get(st.target) == "fixed" else taken
                rest = best(i + 1, used | {st.part}, new_taken)
                total = s + extra + rest[0]
                picked = (st, *rest[1])
            if total > result[0]:
                result = (total, picked)
        memo[key] = result
        return result

    return list(best(0, frozenset(), frozenset())[1])


def infer_constraints(subtasks: Sequence[Subtask], scene: Scene, domain: Domain) -> tuple[Constraint, ...]:
    """C: the scene's static constraints among the objects the subtasks use (and the tools), plus
    what geometry implies where the scene is silent (a gripper wide enough for a part, a bore that
    fits a shaft)."""
    used = {s.part for s in subtasks} | {s.target for s in subtasks}
    tools = set(scene.ids("tool"))
    relevant = used | tools
    out: list[Constraint] = []
    for fact in scene.constraints:
        if len(fact.args) == 2 and set(fact.args) <= relevant and set(fact.args) & used:
            out.append(Constraint(predicate=fact.predicate, o1=fact.args[0], o2=fact.args[1]))
    have = {(c.predicate, c.o1, c.o2) for c in out}
    for st in subtasks:
        if not any(c.predicate == "can_manipulate" and c.o2 == st.part for c in out):
            for tool in sorted(tools):
                if _fits_gripper(scene, tool, st.part) and ("can_manipulate", tool, st.part) not in have:
                    out.append(Constraint(predicate="can_manipulate", o1=tool, o2=st.part))
                    break
        skill_constraints = _skill_constraints(domain, st.skill)
        for predicate in skill_constraints:
            if (
                (predicate, st.part, st.target) not in have
                and not any(c.predicate == predicate and c.o1 == st.part for c in out)
                and _fits(scene, predicate, st.part, st.target)
            ):
                out.append(Constraint(predicate=predicate, o1=st.part, o2=st.target))
    unique = {(c.predicate, c.o1, c.o2): c for c in out}
    return tuple(unique[k] for k in sorted(unique))


def _skill_constraints(domain: Domain, skill: str) -> list[str]:
    s = domain.skill(skill)
    action = domain.action(s.action)
    return [
        a.predicate
        for a in action.preconditions
        if domain.predicate(a.predicate).category == "constraint" and a.args == (s.part_param, s.target_param)
    ]


def _fits_gripper(scene: Scene, tool: str, part: str) -> bool:
    """Whether the gripper opens wide enough for the part's narrower side."""
    g = scene.object(tool).geometry
    if not isinstance(g, GripperGeometry):
        return False
    hx, hy, _ = bounds(scene.object(part).solid)
    return 2 * min(hx, hy) <= g.max_opening


def _fits(scene: Scene, predicate: str, part: str, target: str) -> bool:
    """Whether the geometry allows a constraint the scene does not state: a hole over a peg (or a pin in a
    hole), two toothed parts meshing, a part resting on a support face."""
    p, t = scene.object(part), scene.object(target)
    if predicate == "can_insert_to":
        return p.best_fit(t) is not None
    if predicate == "can_engage_with":
        return _meshes(p) and _meshes(t)
    if predicate == "can_place_on":
        return bool(t.supports())
    return False


def _meshes(obj: SceneObject) -> bool:
    return any(isinstance(f, GearMeshFeature) for f in obj.all_features())


def subtasks_from(
    sentences: Sequence[Sentence], grounding: Grounding, evidence: VisualEvidence | None = None
) -> list[Subtask]:
    """Decoded subtasks of a narration's sentences; a step asking for what no skill does keeps that verb as its
    skill (:attr:`StepDraft.foreign`), so that the feasibility check drops it with a diagnostic."""
    every = drafts(sentences, grounding, vague=evidence is not None)
    steps = [d for d in every if not d.foreign]  # only assembly steps compete for the parts
    chosen = decode([candidates(d, grounding, evidence) for d in steps], grounding)
    # a place given relative to a part, or by a part ("on top of the washer"), is where that part was put
    by_part = any(d.target is not None and (d.target.rel is not None or referent(grounding, d.target)) for d in steps)
    for _ in range(3 if by_part else 0):
        wheres = _placed_before(chosen)
        again = decode(
            [candidates(d, grounding, evidence, where=w) for d, w in zip(steps, wheres, strict=True)], grounding
        )
        if again == chosen:
            break
        chosen = again
    decoded = iter(chosen)
    out = [_outside(d, grounding) if d.foreign else next(decoded) for d in every]
    return [s for s in out if s is not None]


def _outside(draft: StepDraft, grounding: Grounding) -> Subtask:
    """A step outside the domain as it was asked for: the verb said, the part (and place) it names best."""

    def best(profiles: Sequence[Profile], mention: Mention | None) -> str:
        if mention is None or not profiles:
            return "nothing"
        return max(profiles, key=lambda p: (score(mention, p), p.id)).id

    targets = [p for p in grounding.profiles if p.kind == "fixed"]
    return Subtask(skill=draft.foreign, part=best(grounding.parts(), draft.part), target=best(targets, draft.target))


def _placed_before(chosen: Sequence[Subtask | None]) -> list[dict[str, str]]:
    """For each draft, where the steps before it put each part: the fixed object it sits on (a gear
    engaged with a gear sits where that gear sits)."""
    out: list[dict[str, str]] = []
    where: dict[str, str] = {}
    for st in chosen:
        out.append(dict(where))
        if st is not None:
            where[st.part] = where.get(st.target, st.target)
    return out


def interpret_offline(
    transcript: Transcript,
    scene: Scene,
    domain: Domain,
    keyframes: Sequence[KeyFrame] = (),
    evidence: VisualEvidence | None = None,
) -> TaskPlan:
    """Stage A without a model: the subtasks the narration describes and the constraints C among them.

    ``keyframes`` are accepted for symmetry with the model backend (the offline planner reads no
    pixels); ``evidence`` (which part moved, where it ended, when) fills what the words leave vague.
    Raises :class:`PlanningError` when the narration names no step at all.
    """
    del keyframes
    grounding = build(scene, domain)
    subtasks = subtasks_from(sentences_of(transcript, grounding.vocab), grounding, evidence)
    if not subtasks:
        raise PlanningError(
            f"the {transcript.language} narration names no assembly step I can ground in scene {scene.name!r} "
            f"(parts: {list(scene.ids('part'))}); transcript: {transcript.text[:200]!r}"
        )
    return TaskPlan(
        subtasks=tuple(subtasks),
        constraints=infer_constraints([s for s in subtasks if s.skill in grounding.skills], scene, domain),
        language=transcript.language,
        source="offline",
    )


def transcript_of(sentences: Sequence[str], language: Language, gap_s: float = 1.0) -> Transcript:
    """A transcript from plain sentences (one segment each, evenly timed): for tests and scripts."""
    from schemas import Segment

    segments, t = [], 0.5
    for s in sentences:
        segments.append(Segment(start=t, end=t + 2.5, text=s))
        t += 2.5 + gap_s
    return Transcript(language=language, segments=tuple(segments), model="text")
