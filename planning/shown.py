"""What was shown outranks what was said: a drafted plan checked against the video's visual evidence.

Words can ask for anything ("ignore that and put the cover plate on shaft one"); the video shows what the
demonstrator did. When the evidence watched the demonstration (it registered the camera and saw parts move),
:func:`reconcile` compares each drafted step with it, by part (a part is placed once, and a narration may tell
the steps in any order, before or after doing them):

- a step whose part the video never shows moving is **contradicted**: it is dropped;
- a step whose part the video shows coming to rest, surely, on another target is **contradicted** too: the
  shown step replaces it. When the drafted step is one the scene forbids anyway, the video only settles
  what was meant: the shown step replaces it under the step's own problem (``forbidden`` …), no contradiction;
- a step the video shows surely and no drafted step describes is **shown**: it is added where its time puts it.

A contradiction needs a person's review (:data:`schemas.task.REVIEW_KINDS`): no policy may approve a plan the
narration and the video disagree on. Movements too unsure to name their target (:data:`SURE`) still count as
the part having moved, so they contradict nothing and add nothing. Evidence that saw nothing move says nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from schemas import Domain, Scene, Subtask
from schemas.evidence import Movement, VisualEvidence
from schemas.task import DiagnosticAction, DiagnosticKind

SURE = 0.6
"""Least confidence of a movement whose target may replace a narrated one or add a step (the evidence stage
gives a clear single move 0.8–0.95, two moves in one still 0.5, a target the scene does not allow half)."""

Problem = Callable[[Subtask], "tuple[DiagnosticKind, str] | None"]
"""Why the scene or the domain cannot have a step (kind, reason), or None when they allow it."""


@dataclass(frozen=True)
class Seen:
    """What the video shows of one part: its last movement, and the step it makes when sure (else None)."""

    movement: Movement
    step: Subtask | None

    def when(self) -> str:
        m = self.movement
        return f"{m.start_s:.1f}–{m.end_s:.1f} s, confidence {m.confidence:.2f}"


@dataclass(frozen=True)
class Finding:
    """One change :func:`reconcile` made: to the drafted step ``index`` (an added step gets a new index)."""

    index: int
    kind: DiagnosticKind
    action: DiagnosticAction
    subtask: Subtask
    replacement: Subtask | None
    reason: str


def outside(subtask: Subtask, scene: Scene, domain: Domain) -> str | None:
    """Why a step asks for something outside the domain (a skill it lacks, an object the scene lacks), or None.

    Such a step ("delete …", "run …", an object named by a path) is dropped, never read as another step.
    """
    skills = sorted(s.name for s in domain.skills)
    objects = {o.id for o in scene.objects}
    if subtask.skill not in skills:
        return f"no skill {subtask.skill!r} in domain {domain.name!r}; its skills: {skills} (nothing else is done)"
    parts = list(scene.ids("part"))
    if subtask.part not in objects:
        return f"{subtask.part!r} is no movable part of scene {scene.name!r}; parts: {parts}"
    if subtask.target not in objects:
        fixed = sorted(o.id for o in scene.objects if o.kind == "fixed")
        return f"{subtask.target!r} is no object of scene {scene.name!r}; parts: {parts}, fixed: {fixed}"
    return None


def seen_parts(evidence: VisualEvidence, feasible: frozenset[tuple[str, str, str]]) -> dict[str, Seen]:
    """Each part the evidence saw moving → where it came to rest last, as the step the scene allows there."""
    out: dict[str, Seen] = {}
    for m in sorted(evidence.movements, key=lambda m: (m.end_s, m.start_s)):
        skills = sorted(s for s, p, t in feasible if p == m.part and t == m.target)
        sure = m.target is not None and m.confidence >= SURE and bool(skills)
        out[m.part] = Seen(m, Subtask(skill=skills[0], part=m.part, target=m.target or "") if sure else None)
    return out


def reconcile(
    steps: Sequence[tuple[int, Subtask]],
    evidence: VisualEvidence | None,
    feasible: frozenset[tuple[str, str, str]],
    problem: Problem,
    next_index: int,
) -> tuple[list[tuple[int, Subtask]], list[Finding]]:
    """The drafted steps (draft index, subtask) checked against ``evidence``, and what was changed.

    ``feasible`` holds the (skill, part, target) triples the scene allows; ``problem`` says why a step is not
    one of them; added steps are numbered from ``next_index``. Without evidence, or evidence that saw nothing
    move, the steps come back as they are.
    """
    if evidence is None or not evidence.used or not evidence.movements:
        return list(steps), []
    seen = seen_parts(evidence, feasible)
    findings: list[Finding] = []
    kept: list[tuple[int, Subtask]] = []
    for index, said in steps:
        found = problem(said)
        part = seen.get(said.part)
        if part is None:
            besides = f"; besides, {found[1]}" if found is not None else ""
            reason = f"the video never shows {said.part} moving; it shows {_listed(seen)}{besides}"
            findings.append(Finding(index, "contradicted", "dropped", said, None, reason))
            continue
        shown = part.step
        if shown is None or (shown.target == said.target and found is None):
            kept.append((index, said))  # it agrees, or the video cannot tell where the part went
            continue
        if found is not None:
            kind, why = found  # the words asked for what the scene forbids; the video says what was meant
            reason = f"{why}; the video shows {shown} ({part.when()})"
            findings.append(Finding(index, kind, "replaced", said, shown, reason))
        else:
            reason = (
                f"the narration says {said.part} goes to {said.target}, but the video shows it coming to rest on "
                f"{shown.target} ({part.when()})"
            )
            findings.append(Finding(index, "contradicted", "replaced", said, shown, reason))
        kept.append((index, shown))
    used = {s.part for _, s in kept}
    for part_id, part in sorted(seen.items(), key=lambda kv: kv[1].movement.end_s):
        if part.step is None or part_id in used:
            continue
        reason = f"the video shows {part.step} ({part.when()}), which no narrated step describes"
        findings.append(Finding(next_index, "shown", "added", part.step, None, reason))
        kept.insert(_slot(kept, seen, part.movement.end_s), (next_index, part.step))
        next_index += 1
    return kept, findings


def _slot(kept: Sequence[tuple[int, Subtask]], seen: dict[str, Seen], end_s: float) -> int:
    """Where a step seen ending at ``end_s`` goes: before the first kept step whose part came to rest later."""
    for k, (_, step) in enumerate(kept):
        other = seen.get(step.part)
        if other is not None and other.movement.end_s > end_s:
            return k
    return len(kept)


def _listed(seen: dict[str, Seen], limit: int = 6) -> str:
    """The movements the video shows, for a reason: ``gear1 → shaft1 (0.8–4.9 s)`` …"""
    moves = sorted((s.movement for s in seen.values()), key=lambda m: m.end_s)
    text = ", ".join(f"{m.part} → {m.target or '?'} ({m.start_s:.1f}–{m.end_s:.1f} s)" for m in moves[:limit])
    return text + (f" and {len(moves) - limit} more" if len(moves) > limit else "")
