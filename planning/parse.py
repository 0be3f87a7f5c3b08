"""From events to step drafts (events come from :mod:`planning.events`).

Drafts collect, across sentences,
the part and target of one step: a pronoun takes the part last mentioned, a correction replaces
what was just said, a negated phrase is dropped, "pick X up … put it on Y" is one step, and talk
with no part of its own (checks, comments, "that one's in") is no step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from planning.events import Event
from planning.grounding import Grounding, score
from planning.mention import Mention

PLACING = frozenset({"insert", "engage", "place", "put"})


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


@dataclass
class _Draft:
    part: Mention | None = None
    target: Mention | None = None
    pron: bool = False
    verbs: set[str] = field(default_factory=set)
    sentences: list[int] = field(default_factory=list)
    last: str = ""  # the slot filled last: "part" or "target"
    deictic: bool = False  # "put this one there" with nothing to resolve it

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
        )


@dataclass(frozen=True)
class Sentence:
    """One sentence of the narration: its events and where it was said."""

    events: tuple[Event, ...]
    start_s: float
    end_s: float
    text: str


def is_fixed(grounding: Grounding, mention: Mention) -> bool:
    """True when a mention fits a fixed object (a shaft, the base) better than any movable part."""
    best_part = max((score(mention, p) for p in grounding.profiles if p.kind == "part"), default=-99.0)
    best_fixed = max((score(mention, p) for p in grounding.profiles if p.kind == "fixed"), default=-99.0)
    return best_fixed > best_part


def drafts(sentences: Sequence[Sentence], grounding: Grounding, vague: bool = False) -> list[StepDraft]:
    """Step drafts of a narration, in spoken order. With ``vague`` (visual evidence is at hand), a
    placing verb with only a pointing word ("put this one there") is a step too."""
    done: list[_Draft] = []
    times = [(s.start_s, s.end_s, s.text) for s in sentences]
    cur = _Draft()
    last_part: Mention | None = None
    parts_said: list[Mention] = []
    flushed_parts: list[Mention] = []

    def flush() -> None:
        nonlocal cur
        keep = cur.part is not None or (cur.target is not None and cur.verbs & PLACING)
        keep = keep or (vague and cur.deictic and bool(cur.verbs & PLACING))
        if cur.target is None and cur.part is not None and not cur.part.feats and not cur.part.words and not vague:
            keep = False  # a bare "gear" with nowhere to go ("轮，这样就插好了": a misheard filler) says too little
        if cur.pron and cur.part is not None and any(cur.part is m for m in flushed_parts):
            keep = False  # "yeah, that one's in": the part already has its step
        if (
            keep
            and cur.part is None
            and cur.target is not None
            and done
            and done[-1].target is None
            and done[-1].part is not None
            and cur.sentences
            and done[-1].sentences
            and min(cur.sentences) - max(done[-1].sentences) <= 1
        ):
            # "中等大小的齿轮放上去" / "跟两层齿轮啮合": the place of the step just before
            done[-1].target = cur.target
            done[-1].verbs |= cur.verbs
            done[-1].sentences += cur.sentences
            cur = _Draft()
            return
        if keep:
            done.append(cur)
            if cur.part is not None:
                flushed_parts.append(cur.part)
        cur = _Draft()

    for si, sentence in enumerate(sentences):
        verbs = {e.value for e in sentence.events if e.kind == "verb"}
        if "check" in verbs and not verbs & PLACING:
            continue  # "let me check the alignment"
        if _enumeration(sentence, grounding, verbs):
            continue  # "here we have the large gear, the double gear and the small gear"
        prep: str | None = None
        neg = corr = False
        negated: Mention | None = None
        prev_side = False
        placed: list[str] = []
        for ev in sentence.events:
            if ev.kind == "verb":
                prep = None  # "going to take X": a preposition before a verb is no place phrase
                cur.verbs.add(ev.value)
                cur.sentences.append(si)
            elif ev.kind == "prep":
                if ev.value == "ofpost" and placed:
                    # Chinese "X上的Y": X only locates Y
                    slot = placed.pop()
                    setattr(cur, slot, None)
                else:
                    prep = ev.value
            elif ev.kind == "pron":
                earlier = next((m for m in reversed(parts_said) if m is not cur.part), None)
                if prep in ("target", "with") and cur.part is not None and cur.target is None and earlier is not None:
                    cur.target, cur.last = earlier, "target"  # "put the medium gear onto it"
                    cur.sentences.append(si)
                elif cur.part is None:
                    cur.part, cur.pron = last_part, last_part is not None
                    cur.deictic = last_part is None
                    cur.sentences.append(si)
                prep = None
            elif ev.kind == "corr":
                corr, neg = True, False
            elif ev.kind == "neg":
                neg = True
            elif ev.kind == "punct":
                prep = None
                if neg and negated is None:
                    corr, neg = True, False
            elif ev.kind == "noise":
                prep = None
            elif ev.kind == "mention" and ev.mention is not None:
                m = ev.mention
                if prep in ("source", "of") or (prev_side and sentence_language_genitive(prep)):
                    prep, prev_side = None, False
                    continue
                prev_side = m.side
                if (m.side or prep == "with") and m.head is None and cur.last:
                    slot_mention = getattr(cur, cur.last)
                    if slot_mention is not None:
                        setattr(cur, cur.last, slot_mention.merged(m))
                        prep = None
                        continue
                if neg:
                    negated, neg = m, False
                    prep = None
                    continue
                if m.head is None and negated is not None and negated.head is not None:
                    m = m.with_head(negated.head)
                if corr:
                    if not cur.last and done:
                        cur = done.pop()
                        if cur.part is not None and flushed_parts and flushed_parts[-1] is cur.part:
                            flushed_parts.pop()
                    slot = _corrected_slot(grounding, m, prep, cur)
                    old = getattr(cur, slot) if slot in ("part", "target") else None
                    if m.head is None and old is not None:
                        m = m.with_head(old.head)
                    if slot == "new":
                        slot = "part"
                    setattr(cur, slot, m)
                    corr = False
                else:
                    slot = _role(grounding, m, prep, cur)
                    if slot == "new" or (slot == "part" and cur.part is not None and not cur.pron):
                        flush()
                        slot = "part"
                    if (
                        slot == "target"
                        and cur.target is not None
                        and cur.part is not None
                        and prep is None
                        and m.head is not None
                        and is_fixed(grounding, m)
                        and cur.last == "part"
                    ):
                        flush()  # "the left shaft gets the large gear, and the right shaft gets …"
                    if slot == "target" and cur.target is not None:
                        if (cur.target.head is None or (cur.target.fuzzy and not cur.target.feats)) and m.head:
                            cur.target = m  # "中到最左边的轴": a stray or misheard word gives way to a real phrase
                        elif m.head is None and m.feats and not cur.target.feats:
                            cur.target = cur.target.merged(m)  # "die Welle ganz links"
                        prep = None
                        continue  # a second place phrase locates the first
                    setattr(cur, slot, m)
                    if slot == "part":
                        cur.pron = False
                cur.last = slot
                placed.append(slot)
                cur.sentences.append(si)
                if slot == "part":
                    last_part = cur.part
                    parts_said.append(m)
                prep = None
                negated = None
        # end of sentence
        if cur.part is not None and cur.target is not None:
            flush()
        elif cur.part is not None and not cur.pron:
            if cur.verbs & (PLACING - {"put"}):
                flush()
        elif cur.part is not None or cur.target is not None or cur.deictic:
            if (cur.target is not None or (vague and cur.deictic)) and cur.verbs & PLACING:
                flush()
            else:
                cur = _Draft()
        else:
            cur = _Draft()
    flush()
    return [d.frozen(times) for d in done]


def _enumeration(sentence: Sentence, grounding: Grounding, verbs: set[str]) -> bool:
    """Several parts named with no placing verb, no place phrase and no fixed object: a list, not a step."""
    mentions = [e.mention for e in sentence.events if e.kind == "mention" and e.mention is not None]
    if len(mentions) < 2 or verbs & PLACING:
        return False
    if any(e.kind == "prep" and e.value == "target" for e in sentence.events):
        return False
    if len(mentions) == 2 and any(e.kind == "prep" and e.value in ("with", "obj") for e in sentence.events):
        return False  # "中齿轮和双层齿轮…", "the medium gear with the double gear"
    return not any(m.head == "shaft" or is_fixed(grounding, m) for m in mentions)


def sentence_language_genitive(prep: str | None) -> bool:
    """A phrase right after "… side" with no preposition of its own is a genitive ("der Grundplatte")."""
    return prep is None


def _corrected_slot(grounding: Grounding, m: Mention, prep: str | None, cur: _Draft) -> str:
    """The slot a correction replaces: the filled one of the same category, else the one said last."""
    filled = [slot for slot in ("part", "target") if getattr(cur, slot) is not None]
    if not filled:
        return _role(grounding, m, prep, cur)
    if m.head is not None and m.head != "one":
        same = [slot for slot in filled if getattr(cur, slot).head == m.head]
        if len(same) == 1:
            return same[0]
        if prep in ("target", "with") and "target" in filled:
            return "target"
        if is_fixed(grounding, m) and "target" in filled:
            return "target"
    return cur.last or filled[-1]


def _role(grounding: Grounding, m: Mention, prep: str | None, cur: _Draft) -> str:
    if prep == "obj":
        return "part"
    if prep in ("target", "with"):
        return "target"
    if m.head == "shaft" or is_fixed(grounding, m):
        return "target"
    if cur.part is None or cur.pron:
        return "part"
    if cur.target is None:
        return "target"
    return "new"
