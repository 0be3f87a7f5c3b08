"""From events to step drafts (events come from :mod:`planning.events`).

Drafts collect, across sentences,
the part and target of one step: a pronoun takes the part last mentioned, a correction replaces
what was just said, a negated phrase is dropped, "pick X up … put it on Y" is one step, an
apposition names the part again ("the last one, the cover plate"), a phrase naming the part again
is no target ("the big one … the big gear is on the left shaft"), and talk with no part of its own
(comments, "that one's in") is no step. Checks, retractions and steps told out of order are read by
:mod:`planning.discourse`; whether a finished draft is a step at all, by :mod:`planning.keep`.

A :class:`_Reader` walks the sentences once. What lasts across sentences (the drafts done, the draft
being filled, the parts said) is its state; what lasts one sentence (the preposition pending, a
negation or correction under way, the clause's "before"/"after") is a :class:`_Clause`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from planning import discourse
from planning.discourse import placing
from planning.draft import Draft, StepDraft, apposition, corrected_slot, is_fixed, referent, role, same_part
from planning.events import Event
from planning.grounding import Grounding
from planning.keep import joins_previous, worth_keeping
from planning.mention import Mention

__all__ = ["Sentence", "StepDraft", "drafts", "is_fixed", "referent"]


_POSTPOSITIONS = frozenset({"上", "里"})
"""Chinese place words that follow their noun (轴上, 盒子里)."""


@dataclass(frozen=True)
class Sentence:
    """One sentence of the narration: its events and where it was said."""

    events: tuple[Event, ...]
    start_s: float
    end_s: float
    text: str
    language: str = ""


def drafts(sentences: Sequence[Sentence], grounding: Grounding, vague: bool = False) -> list[StepDraft]:
    """Step drafts of a narration, in the order the steps were done. With ``vague`` (visual evidence is at
    hand), a placing verb with only a pointing word ("put this one there") is a step too."""
    reader = _Reader(grounding, vague)
    for si, sentence in enumerate(sentences):
        reader.sentence(si, sentence)
    reader.flush()
    times = [(s.start_s, s.end_s, s.text) for s in sentences]
    return [d.frozen(times) for d in discourse.reorder(reader.done)]


@dataclass
class _Clause:
    """What one sentence carries from event to event."""

    prep: str | None = None
    neg: bool = False
    corr: bool = False
    negated: Mention | None = None
    prev_side: bool = False
    placed: list[str] = field(default_factory=list)
    before: Draft | None = None  # the anchor of "before that"
    before_used: bool = False
    in_before: bool = False  # inside a "before …" clause
    in_after: bool = False  # inside an "after …" clause
    said_own: bool = False
    prev_kind: str = ""
    clause_verb: bool = False  # a verb in this clause
    boundary: bool = False  # a comma or "then" since the part was named
    carried_verbs: set[str] = field(default_factory=set)  # what the step carried over was said to do


class _Reader:
    """The drafts of one narration, read sentence by sentence."""

    def __init__(self, grounding: Grounding, vague: bool) -> None:
        self.grounding, self.vague = grounding, vague
        self.done: list[Draft] = []
        self.cur = Draft()
        self.last_part: Mention | None = None
        self.parts_said: list[Mention] = []
        self.flushed_parts: list[Mention] = []
        self.taken_back: Draft | None = None  # a step "that's wrong" took back: the next sentence may correct it

    # --- drafts done ---------------------------------------------------------------------------------------------

    def flush(self) -> None:
        """End the draft being filled: keep it as a step, give its place to the step before, or drop it."""
        cur, done = self.cur, self.done
        keep = worth_keeping(cur, self.grounding, self.vague, self.flushed_parts)
        if keep and joins_previous(cur, done):
            # "中等大小的齿轮放上去" / "跟两层齿轮啮合": the place of the step just before
            done[-1].target = cur.target
            done[-1].verbs |= cur.verbs
            done[-1].sentences += cur.sentences
        elif keep:
            done.append(cur)
            if cur.part is not None:
                self.flushed_parts.append(cur.part)
        self.cur = Draft()

    def _pop(self) -> Draft:
        d = self.done.pop()
        self.flushed_parts[:] = [m for m in self.flushed_parts if m is not d.part]
        return d

    def take_back(self, si: int, own: bool) -> None:
        """Drop what sentence ``si`` said (``own``), or else the step said just before it."""
        cur, done = self.cur, self.done
        if own:
            while done and done[-1].sentences and min(done[-1].sentences) == si:
                self._pop()
            self.cur = Draft()
            return
        if cur.part is not None and cur.part_si < si and not cur.pron:
            self.cur = Draft()  # "Put the small gear. That's wrong.": the step not even finished
            return
        if cur.sentences and si in cur.sentences and not cur.last:
            self.cur = Draft()  # only a pronoun ("das ist falsch")
        if done and done[-1].sentences and max(done[-1].sentences) >= si - 1:
            self.taken_back = self._pop()

    # --- one sentence --------------------------------------------------------------------------------------------

    def sentence(self, si: int, sentence: Sentence) -> None:
        """Read one sentence's events into the drafts."""
        evs = sentence.events
        corr_next = False
        if self.taken_back is not None:
            first = next((e for e in evs if e.kind in ("mention", "verb", "pron")), None)
            corr_next = first is not None and first.kind == "mention"
            if corr_next:
                self.done.append(self.taken_back)  # "That's wrong. The middle shaft.": a correction after all
            self.taken_back = None
        if discourse.about_error(evs) or _enumeration(sentence, self.grounding):
            return  # "a common mistake is …"; "here we have the large gear, the double gear and …"
        skip = discourse.skipped(evs, sentence.language)
        wrong_at = discourse.retraction(evs)
        c = _Clause(corr=corr_next, carried_verbs=set(self.cur.verbs))
        for ei, ev in enumerate(evs):
            c.prev_kind = evs[ei - 1].kind if ei else ""
            if ei in skip:
                if ev.kind == "mention" and ev.mention is not None and not is_fixed(self.grounding, ev.mention):
                    self.last_part = ev.mention  # "I turn the medium gear … it meshes": "it" is still that gear
                continue
            if ei == wrong_at:
                self.take_back(si, c.said_own)
                break
            self._event(si, sentence, ei, c)
        self._end_of_sentence()

    def _event(self, si: int, sentence: Sentence, ei: int, c: _Clause) -> None:
        evs, ev, cur = sentence.events, sentence.events[ei], self.cur
        kind = ev.kind
        if kind == "order":
            self._order(si, sentence, ei, c)
        elif kind == "pron" and c.prev_kind == "order" and evs[ei - 1].value in ("before", "after"):
            pass  # the "that" of "before that"
        elif kind == "verb":
            c.clause_verb = True
            c.prep = None  # "going to take X": a preposition before a verb is no place phrase
            cur.verbs.add(ev.value)
            cur.sentences.append(si)
        elif kind == "prep":
            if ev.value == "ofpost" and c.placed:
                setattr(cur, c.placed.pop(), None)  # Chinese "X上的Y": X only locates Y
            elif sentence.language == "zh" and c.prev_kind == "mention" and ev.text in _POSTPOSITIONS:
                c.prep = None  # "轴上有…": 上 closes its own place phrase; what follows is no place
            else:
                c.prep = ev.value
        elif kind == "pron":
            self._pronoun(si, c)
        elif kind == "corr":
            c.corr, c.neg, c.clause_verb = True, False, False
        elif kind == "neg":
            c.neg = True
        elif kind == "seq":
            c.boundary = True
            if c.before_used:
                c.before = None  # "在那之前…，之后…": the told-out-of-order part is over
        elif kind in ("punct", "conj"):
            self._boundary(ev, c)
        elif kind == "noise":
            c.prep = None
        elif kind == "edit" and ev.value == "delete":
            # "remove the big gear", "lösche …", "删除…": asked for, but no skill does it; drafted so that the
            # feasibility check drops it with a diagnostic instead of the part being read as some other step
            cur.foreign = cur.foreign or ev.text
            cur.sentences.append(si)
            c.prep = None
        elif kind == "mention" and ev.mention is not None:
            self._mention(si, ev.mention, c)

    def _order(self, si: int, sentence: Sentence, ei: int, c: _Clause) -> None:
        """ "before …", "after …", "before that", 之前: which step is done when."""
        evs, ev = sentence.events, sentence.events[ei]
        c.corr = False  # "wait, before that …": a step was left out, nothing said is replaced
        c.prep = None
        if ev.value == "after":
            c.in_after = not discourse.pronominal(evs, ei)  # "after that" is only "then"
        elif discourse.anaphoric_before(evs, ei, sentence.language):
            if self.cur.part is not None or self.cur.target is not None:
                self.flush()  # "mesh X with Y, but first …": X's step is the anchor
            c.before = self.done[-1] if self.done else None
        elif ev.value == "before_post":
            self.cur.later = bool(self.cur.sentences) and si in self.cur.sentences  # 在盖上盖板之前，…
        else:
            c.in_before = True

    def _pronoun(self, si: int, c: _Clause) -> None:
        """ "it": the place just named before ("put the medium gear onto it"), else the part said last."""
        cur = self.cur
        earlier = next((m for m in reversed(self.parts_said) if not same_part(self.grounding, m, cur.part)), None)
        if c.prep in ("target", "with") and cur.part is not None and cur.target is None and earlier is not None:
            cur.target, cur.last = earlier, "target"
            cur.sentences.append(si)
        elif cur.part is None:
            cur.part, cur.pron = self.last_part, self.last_part is not None
            cur.deictic = self.last_part is None
            cur.sentences.append(si)
            cur.part_si = si
            if c.before is not None and cur.earlier is None:
                cur.earlier = c.before
        c.prep = None

    def _boundary(self, ev: Event, c: _Clause) -> None:
        """A comma, a sentence mark or "and": a clause ends."""
        c.prep = None
        if ev.kind != "punct":
            return
        c.boundary = True
        c.in_before = c.in_after = False
        if self.cur.part_clause:
            self.cur.part_clause, self.cur.unknown = False, ev.number
        if c.corr and (c.clause_verb or ev.number):
            c.corr = False  # "等一下，我的电话响了": a clause of its own came between, no correction follows
        c.clause_verb = False
        if c.neg and c.negated is None:
            c.corr, c.neg = True, False

    # --- a noun phrase -------------------------------------------------------------------------------------------

    def _mention(self, si: int, m: Mention, c: _Clause) -> None:
        """Put a noun phrase in the slot it fills: the part, the target, or a new step's part."""
        cur, grounding = self.cur, self.grounding
        if c.prep in ("source", "of") or (c.prev_side and c.prep is None):
            c.prep, c.prev_side = None, False  # "from the table", "the left side of the plate"
            return
        c.said_own = True
        c.prev_side = m.side
        if m.rel is not None and m.rel.pronoun:  # "next to it": the part said before this step's own
            it = next((x for x in reversed(self.parts_said) if not same_part(grounding, x, cur.part)), None)
            m = replace(m, rel=replace(m.rel, landmark=it, pronoun=False))
        if (m.side or c.prep == "with") and m.head is None and m.rel is None and cur.last:
            slot_mention = getattr(cur, cur.last)
            if slot_mention is not None:
                setattr(cur, cur.last, slot_mention.merged(m))
                c.prep = None
                return
        if c.neg:
            c.negated, c.neg, c.prep = m, False, None
            return
        if m.head is None and c.negated is not None and c.negated.head is not None:
            m = m.with_head(c.negated.head)
        if c.corr:
            slot, m = self._corrected(m, c)
        elif apposition(grounding, cur, m, c.prev_kind, c.prep):
            slot = "part"  # "the last one, the cover plate, …": the same thing, named better
            cur.part = m
        else:
            found = self._placed(si, m, c)
            if found is None:
                c.prep = None
                return
            slot = found
        self._filled(si, slot, m, c)

    def _corrected(self, m: Mention, c: _Clause) -> tuple[str, Mention]:
        """ "no, sorry, the middle one": the phrase replaces the slot it corrects."""
        if not self.cur.last and self.done:
            self.cur = self.done.pop()
            if self.cur.part is not None and self.flushed_parts and self.flushed_parts[-1] is self.cur.part:
                self.flushed_parts.pop()
        slot = corrected_slot(self.grounding, m, c.prep, self.cur)
        old = getattr(self.cur, slot) if slot in ("part", "target") else None
        if m.head is None and old is not None:
            m = m.with_head(old.head)
        slot = "part" if slot == "new" else slot
        setattr(self.cur, slot, m)
        c.corr = False
        return slot, m

    def _placed(self, si: int, m: Mention, c: _Clause) -> str | None:
        """The slot an ordinary phrase fills; None when it only names again what is there."""
        grounding, cur = self.grounding, self.cur
        slot = role(grounding, m, c.prep, cur, si)
        if slot == "target" and c.prep is None and c.boundary and not is_fixed(grounding, m):
            slot = "new"  # "the small gear, then the big gear": a part given no place is another step's
        if slot == "same":
            if cur.part is not None and cur.part.head is None and m.head is not None:
                cur.part = m  # "the big one … the big gear": the part named again, not its place
            return None
        if slot == "new" or (slot == "part" and cur.part is not None and not cur.pron):
            # "… this little gearbox. | I grab the biggest gear": the verb is the new one's
            moved = cur.verbs - c.carried_verbs if cur.part_si < si else set()
            cur.verbs -= moved
            self.flush()
            self.cur.verbs |= moved
            cur, slot = self.cur, "part"
        if (
            slot == "target"
            and cur.target is not None
            and cur.part is not None
            and c.prep is None
            and m.head is not None
            and is_fixed(grounding, m)
            and cur.last == "part"
        ):
            self.flush()  # "the left shaft gets the large gear, and the right shaft gets …"
            cur = self.cur
        if slot == "target" and cur.target is not None:
            if (cur.target.head is None or (cur.target.fuzzy and not cur.target.feats)) and m.head:
                cur.target = m  # "中到最左边的轴": a stray or misheard word gives way to a real phrase
            elif m.head is None and m.feats and not cur.target.feats:
                cur.target = cur.target.merged(m)  # "die Welle ganz links"
            return None  # a second place phrase locates the first
        setattr(cur, slot, m)
        if slot == "part":
            cur.pron = False
            cur.handled = c.prep == "obj"
        return slot

    def _filled(self, si: int, slot: str, m: Mention, c: _Clause) -> None:
        """Bookkeeping after a phrase filled ``slot`` of the current draft."""
        cur = self.cur
        cur.last = slot
        c.placed.append(slot)
        cur.sentences.append(si)
        if slot == "part":
            self.last_part = cur.part
            self.parts_said.append(m)
            cur.part_si, cur.part_clause = si, True
            c.boundary = False
        if c.before is not None and cur.earlier is None:
            cur.earlier, c.before_used = c.before, True
        cur.later = cur.later or c.in_before
        cur.sooner = cur.sooner or c.in_after
        c.prep = None
        c.negated = None

    def _end_of_sentence(self) -> None:
        """A draft with a part and a place is done; one with a part and a particular verb too; the rest waits."""
        cur = self.cur
        if cur.part is not None and (cur.target is not None or cur.foreign):
            self.flush()
        elif cur.part is not None and not cur.pron:
            if placing(cur.verbs) - {"put"}:
                self.flush()
        elif cur.part is not None or cur.target is not None or cur.deictic:
            if (cur.target is not None or (self.vague and cur.deictic)) and placing(cur.verbs):
                self.flush()
            else:
                self.cur = Draft()
        else:
            self.cur = Draft()


def _enumeration(sentence: Sentence, grounding: Grounding) -> bool:
    """Several parts named with no placing verb, no place phrase and no fixed object: a list, not a step."""
    verbs = {e.value for e in sentence.events if e.kind == "verb"}
    mentions = [e.mention for e in sentence.events if e.kind == "mention" and e.mention is not None]
    if len(mentions) < 2 or placing(verbs):
        return False
    if any(e.kind == "prep" and e.value == "target" for e in sentence.events):
        return False
    if len(mentions) == 2 and any(e.kind == "prep" and e.value in ("with", "obj") for e in sentence.events):
        return False  # "中齿轮和双层齿轮…", "the medium gear with the double gear"
    first = next(i for i, e in enumerate(sentence.events) if e.kind == "mention")
    if any(e.kind == "seq" for e in sentence.events[first:]):
        return False  # "first the small one, then the big gear": steps in turn, not a list
    return not any(grounding.fixed_kind(m.head) or is_fixed(grounding, m) for m in mentions)
