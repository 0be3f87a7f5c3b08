"""One round of refinement of Stage A's answer from a reviewer's words, offline.

Feedback is parsed with the same tokeniser, lexicon and grounding as the narration. Each sentence
is one edit; step numbers always refer to the plan the reviewer saw:

- replace: "the second step is the small gear onto the right shaft", "step 3 goes on the middle
  shaft" (only the target changes), "Schritt 2: kleines Zahnrad auf die rechte Welle", "第二步是…";
- delete: "drop the last step", "remove step 3", "lösche den letzten Schritt", "删除最后一步";
- swap: "swap steps 2 and 3", "swap the first two", "tausche Schritt 2 und 3", "交换第二步和第三步", "前两步对调";
- move: "move step 2 before step 1", "put the last step first", "Schritt 3 nach vorne", "第四步挪到第一步后面"
  (the others keep their order); a step named by its part moves too ("do the cover plate last");
- add: "after step 1, add: insert the double gear onto the middle shaft", "am Ende fehlt: …", "在最后加上…";
- approve: "looks good", "passt", "可以".

The feedback's language is its own (:mod:`planning.feedback`): a German video may get English feedback. Feedback
nothing can be applied from raises :class:`planning.feedback.FeedbackNotUnderstood`, naming what was not
understood, with examples.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

from planning.errors import PlanningError
from planning.events import Event, events
from planning.feedback import examples, languages_by_fit, not_understood
from planning.grounding import Grounding, build, score
from planning.interpret import candidates, infer_constraints
from planning.parse import Sentence, StepDraft, drafts, is_fixed
from planning.text import Token, tokenize
from schemas import Domain, Language, Scene, Subtask, TaskPlan

KEEP_OLD = 2.0
"""Bonus for keeping the part/target/skill of the step being replaced when the feedback is silent on it."""


@dataclass
class _Edits:
    replace: list[tuple[int, StepDraft]] = field(default_factory=list)
    delete: set[int] = field(default_factory=set)
    swap: list[tuple[int, int]] = field(default_factory=list)
    add: list[tuple[float, StepDraft]] = field(default_factory=list)
    move: list[tuple[int, float]] = field(default_factory=list)
    """(step, the key it moves to): a key between two steps' indices puts it between them."""
    approve: bool = False
    unparsed: list[str] = field(default_factory=list)
    """Sentences of the feedback that asked for nothing this parser knows."""

    def any(self) -> bool:
        """True when the feedback asks for at least one change."""
        return bool(self.replace or self.delete or self.swap or self.add or self.move)


def refine_offline(plan: TaskPlan, feedback: str, language: Language | None, scene: Scene, domain: Domain) -> TaskPlan:
    """The plan after one round of feedback; the same plan when the feedback approves it.

    ``language``: the feedback's language; None reads it from the feedback (any of en/de/zh, whatever the
    video's language). Raises :class:`planning.feedback.FeedbackNotUnderstood` (a :class:`PlanningError`)
    when the feedback asks for nothing this parser can apply.
    """
    grounding = build(scene, domain)
    language, edits = understand(feedback, language, len(plan.subtasks), grounding, plan.language or "en")
    if not edits.any():
        if edits.approve or not feedback.strip():
            return plan
        raise not_understood(feedback, language, grounding.vocab, examples(scene, domain), unparsed=edits.unparsed)
    steps: list[tuple[float, Subtask | None]] = [(float(i), s) for i, s in enumerate(plan.subtasks)]
    pending = {i for i, _ in edits.replace} | edits.delete
    for i, draft in edits.replace:
        if 0 <= i < len(steps):
            old = steps[i][1]
            others = [s for j, (_, s) in enumerate(steps) if j not in pending and s is not None]
            chosen = _choose(draft, grounding, others, old, allow=others)
            twin = next((j for j, (_, s) in enumerate(steps) if j != i and j not in pending and s == chosen), None)
            if twin is not None:  # "step 5 should be X" where X is step 3: X moves there, the rest keep their order
                steps[twin] = (i + 0.5 if twin < i else i - 0.5, chosen)
            else:
                steps[i] = (float(i), chosen)
            pending.discard(i)
    for i, j in edits.swap:
        if 0 <= i < len(steps) and 0 <= j < len(steps):
            (ki, si), (kj, sj) = steps[i], steps[j]
            steps[i], steps[j] = (ki, sj), (kj, si)
    for i, key in edits.move:
        if 0 <= i < len(steps):
            steps[i] = (key, steps[i][1])
    kept = [(k, s) for j, (k, s) in enumerate(steps) if j not in edits.delete]
    for position, draft in edits.add:
        others = [s for _, s in kept if s is not None]
        kept.append((position, _choose(draft, grounding, others, None)))
    kept.sort(key=lambda ks: ks[0])
    subtasks = tuple(s for _, s in kept if s is not None)
    if not subtasks:
        raise PlanningError(f"the feedback {feedback!r} leaves no step; a plan needs at least one")
    return TaskPlan(
        subtasks=subtasks,
        constraints=infer_constraints(subtasks, scene, domain),
        language=plan.language,
        source=f"{plan.source}+refined" if plan.source else "refined",
    )


def unapplied(plan: TaskPlan, feedback: str, scene: Scene, domain: Domain) -> list[str]:
    """The sentences of ``feedback`` (read in its own language) that asked for nothing this parser knows, when
    other sentences were applied: what the reviewer should hear was ignored."""
    _lang, edits = understand(feedback, None, len(plan.subtasks), build(scene, domain), plan.language or "en")
    return list(edits.unparsed) if edits.any() else []


def understand(
    feedback: str, language: Language | None, n_steps: int, grounding: Grounding, default: Language = "en"
) -> tuple[Language, _Edits]:
    """The feedback's language and its edits. With ``language`` None every language is tried, the likeliest
    first (:func:`planning.feedback.languages_by_fit`, ties: ``default``); the first that finds an edit (or an
    approval) wins, else the likeliest one is reported."""
    if language is not None:
        return language, parse_feedback(feedback, language, n_steps, grounding)
    tried: list[tuple[Language, _Edits]] = []
    for lang in languages_by_fit(feedback, grounding.vocab, default):
        edits = parse_feedback(feedback, lang, n_steps, grounding)
        if edits.any() or edits.approve:
            return lang, edits
        tried.append((lang, edits))
    return tried[0]


def parse_feedback(feedback: str, language: Language, n_steps: int, grounding: Grounding) -> _Edits:
    """The edits a feedback text asks for (indices 0-based, referring to the reviewed plan)."""
    # German ordinals written as digits: "der 2. Schritt" is no sentence end
    text = re.sub(
        r"\b(der|den|dem|im|beim|zum|vom|ab|des|die)\s+(\d+)\.\s*(?=schritt)", r"\1 \2 ", feedback, flags=re.IGNORECASE
    )
    tokens = tokenize(text, language, grounding.vocab)
    groups: list[list[Token]] = [[]]
    for tok in tokens:
        groups[-1].append(tok)
        if tok.sentence_end:
            groups.append([])
    edits = _Edits()
    for group in groups:
        if group and not all(t.punct for t in group):
            before = (len(edits.replace), len(edits.delete), len(edits.swap), len(edits.add), edits.approve)
            _parse_sentence(events(group, language, mode="feedback"), n_steps, grounding, edits)
            if before == (len(edits.replace), len(edits.delete), len(edits.swap), len(edits.add), edits.approve):
                edits.unparsed.append(_text(group, language))
    return edits


def _text(tokens: Sequence[Token], language: Language) -> str:
    """A sentence's tokens as text again (normalised: lower case, folded)."""
    glue = "" if language == "zh" else " "
    text = glue.join(t.text for t in tokens if not t.sentence_end).strip()
    return re.sub(r"\s+([,;:，、；：])", r"\1", text)  # no space before a comma


def _refs(evs: Sequence[Event], n_steps: int) -> list[int]:
    """0-based step indices named in a sentence ("step 2", "the second step", "第二步", "the last step")."""
    out: list[int] = []
    for k, e in enumerate(evs):
        if e.kind != "step":
            continue
        prev = evs[k - 1] if k > 0 else None
        nxt = evs[k + 1] if k + 1 < len(evs) else None
        if prev is not None and prev.kind == "num":
            run = []
            for earlier in reversed(evs[:k]):  # "the second and third step"
                if earlier.kind == "num":
                    run.append(earlier.number - 1)
                elif earlier.kind not in ("prep", "step"):
                    break
            out.extend(reversed(run))
        elif prev is not None and prev.kind == "where" and prev.value == "last":
            out.append(n_steps - 1)
        if (
            prev is not None
            and prev.kind == "num"
            and k >= 2
            and evs[k - 2].kind == "where"
            and evs[k - 2].value == "before"
        ):
            out[-1:] = list(range(prev.number))  # 前两步: the first two steps
        if (
            nxt is not None
            and nxt.kind == "num"
            and nxt.value != "ord"
            and not (prev is not None and prev.kind == "num")
        ):
            out.append(nxt.number - 1)
            for later in evs[k + 2 :]:
                if later.kind == "num":
                    out.append(later.number - 1)
                elif later.kind not in ("prep", "step"):
                    break
    if not out and any(e.kind == "edit" and e.value == "swap" for e in evs):
        out = [e.number - 1 for e in evs if e.kind == "num"]  # "swap the first two", "swap 1 and 2"
    if not out and any(e.kind == "where" and e.value == "last" for e in evs):
        out.append(n_steps - 1)
    seen: list[int] = []
    for i in out:
        if i not in seen:
            seen.append(i)
    return seen


def _position(evs: Sequence[Event], refs: list[int], n_steps: int) -> float:
    where = [e.value for e in evs if e.kind == "where"]
    if "after" in where and refs:
        return refs[0] + 0.5
    if "before" in where and refs:
        return refs[0] - 0.5
    if "start" in where:
        return -0.5
    return n_steps - 0.5 + 1


def _move(evs: Sequence[Event], refs: list[int], n_steps: int) -> tuple[int, float] | None:
    """A step moved elsewhere, the others keeping their order: "move step 2 before step 1", "put the last step
    first", "Schritt 3 nach vorne", "第四步挪到第一步后面" — (the step, the key it moves to), or None."""
    if not refs:
        return None
    moved, key = refs[0], None
    for k, e in enumerate(evs):
        nxt = evs[k + 1] if k + 1 < len(evs) else None
        prev = evs[k - 1] if k > 0 else None
        if e.kind == "where" and e.value == "last" and nxt is not None and nxt.kind == "step":
            continue  # "the last step": which step, not where it goes
        if e.kind == "where" and e.value == "start":
            key = -1.0
        elif e.kind == "where" and e.value == "last" and k > 0:
            key = n_steps + 0.0
        elif e.kind == "where" and e.value in ("before", "after"):
            anchor = _anchor(evs, k, refs, moved)
            if anchor is not None:
                key = anchor + (-0.5 if e.value == "before" else 0.5)
        elif e.kind == "num" and e.value == "ord" and _place_word(prev, nxt) and e.number - 1 != moved:
            place = e.number - 1  # "so it comes second": that place in the plan
            key = place - 0.5 if place < moved else place + 0.5
    return (moved, key) if key is not None else None


def _place_word(prev: Event | None, nxt: Event | None) -> bool:
    """An ordinal that says where a step goes ("… comes second"), not which step ("the second step")."""
    return not (prev is not None and prev.kind == "where") and not (nxt is not None and nxt.kind == "step")


def _anchor(evs: Sequence[Event], k: int, refs: list[int], moved: int) -> int | None:
    """The step a "before"/"after" at ``k`` is measured from: the step named next ("before step 1", "after the
    second"), or in Chinese the step named just before it (第一步前面)."""
    others = [r for r in refs if r != moved]
    after = evs[k + 1 :]
    if any(e.kind == "step" for e in after[:3]) and others:
        return others[0]
    nxt = after[0] if after else None
    if nxt is not None and nxt.kind == "num":
        return nxt.number - 1
    before = evs[:k]
    if before and before[-1].kind == "step" and others:
        return others[-1]  # 第一步前面: a postposition
    return None


def _parse_sentence(evs: list[Event], n_steps: int, grounding: Grounding, edits: _Edits) -> None:
    kinds = {e.value for e in evs if e.kind == "edit"}
    refs = _refs(evs, n_steps)
    content = [e for e in evs if e.kind not in ("step", "num", "edit", "where")]
    draft = _draft(content, grounding)
    # a move names steps by number only: no phrase for a part, or one only heard as a sound-alike ("comes")
    vague = draft is None or (draft.target is None and (draft.part is None or draft.part.fuzzy))
    move = _move(evs, refs, n_steps) if vague else None
    if "swap" in kinds and len(refs) >= 2:
        edits.swap.append((refs[0], refs[1]))
    elif "delete" in kinds and refs and draft is None:
        edits.delete.update(refs)
    elif "add" in kinds and draft is not None:
        edits.add.append((_position(evs, refs, n_steps), draft))
    elif move is not None:
        edits.move.append(move)
    elif draft is not None and refs:
        edits.replace.append((refs[0], draft))
    elif draft is not None and "delete" in kinds:
        edits.replace.append((-1, draft))  # "remove the small gear" without a step number: ignored below
    elif "approve" in kinds and not refs:
        edits.approve = True


def _draft(content: list[Event], grounding: Grounding) -> StepDraft | None:
    if not any(e.kind == "mention" for e in content):
        return None
    found = drafts([Sentence(tuple(content), 0.0, 0.0, "")], grounding)
    if found:
        return found[0]
    part = target = None
    verbs = frozenset(e.value for e in content if e.kind == "verb")
    prep = None
    for e in content:
        if e.kind == "prep":
            prep = e.value
        elif e.kind == "mention" and e.mention is not None:
            if prep in ("target", "with") or is_fixed(grounding, e.mention):
                target = target or e.mention
            else:
                part = part or e.mention
            prep = None
    return StepDraft(part, target, verbs)


def _choose(
    draft: StepDraft,
    grounding: Grounding,
    others: Sequence[Subtask],
    old: Subtask | None,
    allow: Sequence[Subtask] = (),
) -> Subtask:
    """The best subtask for a feedback phrase that reuses no part of ``others`` (except as one of ``allow``)."""
    used = {s.part for s in others}
    best: tuple[float, Subtask] | None = None
    for choice in candidates(draft, grounding, limit=10_000):
        st = choice.subtask
        if st.part in used and st not in allow:
            continue
        s = choice.score
        if old is not None:
            s += KEEP_OLD if draft.part is None and st.part == old.part else 0.0
            s += KEEP_OLD if draft.target is None and st.target == old.target else 0.0
            s += 0.5 if st.skill == old.skill else 0.0
        if best is None or s > best[0]:
            best = (s, st)
    if best is None:
        raise PlanningError(f"no subtask fits the feedback phrase {draft.text!r} without reusing a part")
    return best[1]


__all__ = ["parse_feedback", "refine_offline", "score", "unapplied", "understand"]
