"""Sentence-level discourse of a narration: which clauses describe no step, which are taken back, and
the order the steps were done in when the narrator tells them out of order.

- A clause whose verb is a check ("let me check …", "to test the mesh with the double gear", "um zu
  sehen, ob …", "试试…") or that only turns a part ("I give it a spin") is no step, whatever placing
  verb it names: that verb is what is being checked. In English and Chinese a check verb that
  follows a whole step in the same clause ("slide it on to check it fits") only cuts the clause.
- A clause whose verb is negated ("don't put …", "别把…") is no step.
- A sentence about a mistake ("a common mistake is to …", "ein Fehler", "常见的错误") is no step.
- A judgement ("that's wrong", "das ist falsch", "这是错的") with no replacement after it takes back
  what its sentence said, or, standing alone, the step said just before.
- "before that" / "vorher" / "在那之前" puts the steps that follow it before the step said last; a
  "before" clause ("before the cover goes on, …", "bevor …", "在盖上盖板之前，…") puts its own step
  after the rest of its sentence, an "after" clause told last ("…, after putting the double gear on
  the middle shaft", "…, nachdem ich …") before it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from itertools import pairwise
from typing import Protocol, TypeVar

from planning.events import Event

HANDLING = frozenset({"pick", "check", "turn"})
"""Verb values that put nothing in place; every other one (a skill of the domain, or "put") places a part."""


def placing(verbs: Iterable[str]) -> frozenset[str]:
    """The verb values among ``verbs`` that place a part (a skill's, or "put")."""
    return frozenset(verbs) - HANDLING


def clauses(evs: Sequence[Event]) -> list[range]:
    """Index ranges of a sentence's clauses: cut at punctuation, sequencing and ordering words, and at an
    "and" that starts a second verb ("slide it on and make sure it sits")."""
    cuts = [0]
    for i, e in enumerate(evs):
        if e.kind in ("punct", "seq", "order"):
            cuts += [i, i + 1]
        elif e.kind == "conj":
            j = i + 1
            while j < len(evs) and evs[j].kind == "pron":
                j += 1
            if j < len(evs) and evs[j].kind == "verb":
                cuts += [i, i + 1]
    cuts.append(len(evs))
    spans = sorted(set(cuts))
    return [range(a, b) for a, b in pairwise(spans) if b > a]


def _negated_verb(evs: Sequence[Event], span: range) -> bool:
    """ "don't put …", "never slide …", "别把…": a negation right before the verb (or Chinese 把)."""
    for i in span:
        if evs[i].kind == "neg" and i + 1 in span:
            nxt = evs[i + 1]
            if nxt.kind == "verb" or (nxt.kind, nxt.value) == ("prep", "obj"):
                return True
    return False


def skipped(evs: Sequence[Event], language: str) -> set[int]:
    """Indices of the events in clauses that describe no step (checks, turning, negated verbs)."""
    out: set[int] = set()
    for span in clauses(evs):
        verbs = [(i, evs[i].value) for i in span if evs[i].kind == "verb"]
        values = {v for _, v in verbs}
        if _negated_verb(evs, span):
            out.update(span)
            continue
        checks = [i for i, v in verbs if v == "check"]
        if checks:
            start = span.start
            placing_at = [i for i, v in verbs if v not in HANDLING and i < checks[0]]
            said = [i for i in span if evs[i].kind == "mention" and i < checks[0]]
            if language in ("en", "zh") and placing_at and said:
                start = checks[0]  # "slide the gear on to check it fits": the step, then the check
            out.update(range(start, span.stop))
        elif "turn" in values and not placing(values):
            out.update(span)
    return out


def about_error(evs: Sequence[Event]) -> bool:
    """True for a sentence that talks about a mistake ("a common mistake is to …")."""
    return any(e.kind == "wrong" for e in evs)


def retraction(evs: Sequence[Event]) -> int | None:
    """Index of a judgement "that's wrong" that no replacement follows in its sentence (None if there is none)."""
    for i, e in enumerate(evs):
        if (e.kind, e.value) == ("corr", "wrong") and not any(x.kind == "mention" for x in evs[i + 1 :]):
            return i
    return None


def anaphoric_before(evs: Sequence[Event], i: int, language: str) -> bool:
    """Whether the ordering word at ``i`` means "before that" (the steps after it come earlier) rather than
    opening a "before" clause ("before the cover goes on"); for Chinese 之前 (after its clause): whether its
    clause says nothing of its own ("在那之前", "之前，…")."""
    e = evs[i]
    if e.value == "before_that":
        return True
    if e.value == "before_post" or language == "zh":
        j = i - 1
        while j >= 0 and evs[j].kind not in ("punct", "seq"):
            if evs[j].kind in ("mention", "verb"):
                return False
            j -= 1
        return True
    return pronominal(evs, i)


def pronominal(evs: Sequence[Event], i: int) -> bool:
    """Whether the ordering word at ``i`` stands for "… that" ("before that", "after this") or alone."""
    nxt = evs[i + 1] if i + 1 < len(evs) else None
    return nxt is None or nxt.kind in ("pron", "punct")


class Ordered(Protocol):
    """A draft as the reordering sees it."""

    @property
    def earlier(self) -> object | None: ...  # the draft this one was done right before
    @property
    def later(self) -> bool: ...  # said in a "before …" clause
    @property
    def sooner(self) -> bool: ...  # said in an "after …" clause
    @property
    def sentences(self) -> list[int]: ...


D = TypeVar("D", bound=Ordered)


def reorder(drafts: Sequence[D]) -> list[D]:
    """Drafts in the order their steps were done: one said after "before that" goes right before its
    anchor (the draft said last before the marker), a "before" clause's draft after the rest of its
    sentence and an "after" clause's draft before it."""
    out: list[D] = []
    for d in drafts:
        anchor = next((k for k, x in enumerate(out) if x is d.earlier), None)
        if anchor is None:
            out.append(d)
        else:
            out.insert(anchor, d)
    for d in [x for x in out if x.later and x.sentences]:
        si = min(d.sentences)
        at = out.index(d)
        rest = [k for k, x in enumerate(out) if k > at and x.sentences and min(x.sentences) == si]
        if rest:
            out.insert(rest[-1], out.pop(at))
    for d in [x for x in out if x.sooner and x.sentences]:
        si = min(d.sentences)
        at = out.index(d)
        first = next((k for k, x in enumerate(out) if k < at and x.sentences and min(x.sentences) == si), None)
        if first is not None:
            out.insert(first, out.pop(at))
    return out
