"""The draft of one step while the parser reads it, and which slot (part or target) a phrase fills.

A phrase after a placing preposition, a fixed object or a place given relative to something is the
target; the first other phrase is the part; a phrase naming the part again is no target (a thing is
never placed onto itself); one with no preposition after a comma or "then" starts another step; a
correction replaces the slot of its own kind; an apposition renames a vague part.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from planning.discourse import placing
from planning.grounding import Grounding, Profile, score
from planning.mention import Mention


@dataclass(frozen=True)
class StepDraft:
    """What the narration said about one step, before it is decoded into a subtask."""

    part: Mention | None
    target: Mention | None
    verbs: frozenset[str] = frozenset()
    part_from_pronoun: bool = False
    start_s: float = 0.0
    end_s: float = 0.0
    text: str = ""
    foreign: str = ""
    """A verb asking for what no skill does ("delete", "entferne", "删除"), said with no placing verb: the words as
    said. Such a step is outside the domain: it is drafted with that verb as its skill, for the check to drop."""


@dataclass
class Draft:
    part: Mention | None = None
    target: Mention | None = None
    pron: bool = False
    verbs: set[str] = field(default_factory=set)
    sentences: list[int] = field(default_factory=list)
    last: str = ""  # the slot filled last: "part" or "target"
    deictic: bool = False  # "put this one there" with nothing to resolve it
    part_si: int = -1  # the sentence the part was named in
    part_clause: bool = False  # the clause the part was named in is still going on
    unknown: int = 0  # words no entry knew in the part's clause (an off-task remark's verbs, mostly)
    earlier: Draft | None = None  # said after "before that": done right before this draft
    later: bool = False  # said in a "before …" clause: done after the rest of its sentence
    sooner: bool = False  # said in an "after …" clause: done before the rest of its sentence
    handled: bool = False  # the part is the object of 把/将: the clause does something to it, even unheard
    foreign: str = ""  # a removing verb was said ("remove", "lösche", "删除"): no skill of the domain does that

    def frozen(self, times: Sequence[tuple[float, float, str]]) -> StepDraft:
        spans = [times[i] for i in sorted(set(self.sentences))] or [(0.0, 0.0, "")]
        return StepDraft(
            self.part,
            self.target,
            frozenset(self.verbs),
            self.pron,
            spans[0][0],
            spans[-1][1],
            " ".join(s[2] for s in spans),
            # a removing verb beside a placing one is no request of its own ("remove the cap and slide it on")
            self.foreign if not placing(self.verbs) else "",
        )


def is_fixed(grounding: Grounding, mention: Mention) -> bool:
    """True when a mention fits a fixed object (a shaft, the base) better than any movable part."""
    best_part = max((score(mention, p) for p in grounding.profiles if p.kind == "part"), default=-99.0)
    best_fixed = max((score(mention, p) for p in grounding.profiles if p.kind == "fixed"), default=-99.0)
    return best_fixed > best_part


def referent(grounding: Grounding, mention: Mention | None) -> Profile | None:
    """The one movable part a mention fits best, or None when it fits none or several equally."""
    if mention is None:
        return None
    ranked = sorted(((score(mention, p), p.id) for p in grounding.parts()), reverse=True)
    if not ranked or ranked[0][0] <= 0 or (len(ranked) > 1 and ranked[1][0] == ranked[0][0]):
        return None
    return grounding.profile(ranked[0][1])


def same_part(grounding: Grounding, a: Mention | None, b: Mention | None) -> bool:
    """Whether two phrases name the same part: the same phrase, or both single out the same part."""
    if a is None or b is None:
        return False
    return a is b or (referent(grounding, a) is not None and referent(grounding, a) == referent(grounding, b))


def apposition(grounding: Grounding, cur: Draft, m: Mention, prev_kind: str, prep: str | None) -> bool:
    """A part phrase right after a comma that renames a vague part ("the last one, the cover plate")."""
    return (
        prev_kind == "punct"
        and prep is None
        and cur.last == "part"
        and cur.part is not None
        and cur.part.head is None
        and not cur.pron
        and m.head is not None
        and not is_fixed(grounding, m)
    )


def corrected_slot(grounding: Grounding, m: Mention, prep: str | None, cur: Draft) -> str:
    """The slot a correction replaces: the filled one of the same category, else the one said last."""
    filled = [slot for slot in ("part", "target") if getattr(cur, slot) is not None]
    if not filled:
        found = role(grounding, m, prep, cur)
        return "part" if found == "same" else found
    if m.head is not None and m.head != "one":
        same = [slot for slot in filled if getattr(cur, slot).head == m.head]
        if len(same) == 1:
            return same[0]
        if prep in ("target", "with") and "target" in filled:
            return "target"
        if is_fixed(grounding, m) and "target" in filled:
            return "target"
    if is_fixed(grounding, m) and "target" not in filled:
        return "target"  # "小的，应该是放右边": a place where none was said yet is no correction of the part
    return cur.last or filled[-1]


def role(grounding: Grounding, m: Mention, prep: str | None, cur: Draft, si: int = -1) -> str:
    """Which slot a mention fills: ``part``, ``target``, ``new`` (a new step's part) or ``same`` (the part
    named again)."""
    if prep == "obj":
        return "part"
    if prep in ("target", "with") or m.rel is not None:
        return "target"  # a place phrase, or a place given relative to something ("next to the big gear")
    if grounding.fixed_kind(m.head) or is_fixed(grounding, m):
        return "target"
    if cur.part is None or cur.pron:
        return "part"
    mine = referent(grounding, m)
    if mine is not None and mine == referent(grounding, cur.part):
        return "same"  # a thing is never placed onto itself
    if cur.target is None and (cur.part_si == si or si < 0):
        return "target"
    return "new"  # a new sentence's subject: "The small gear first. The big gear goes on the left shaft."
