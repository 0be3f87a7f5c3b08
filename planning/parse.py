"""From events to step drafts (events come from :mod:`planning.events`).

Drafts collect, across sentences,
the part and target of one step: a pronoun takes the part last mentioned, a correction replaces
what was just said, a negated phrase is dropped, "pick X up … put it on Y" is one step, an
apposition names the part again ("the last one, the cover plate"), a phrase naming the part again
is no target ("the big one … the big gear is on the left shaft"), and talk with no part of its own
(comments, "that one's in") is no step. Checks, retractions and steps told out of order are read by
:mod:`planning.discourse`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from planning import discourse
from planning.discourse import placing
from planning.draft import Draft, StepDraft, apposition, corrected_slot, is_fixed, referent, role, same_part
from planning.events import Event
from planning.grounding import Grounding
from planning.mention import Mention

__all__ = ["Sentence", "StepDraft", "drafts", "is_fixed", "referent"]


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
    done: list[Draft] = []
    times = [(s.start_s, s.end_s, s.text) for s in sentences]
    cur = Draft()
    last_part: Mention | None = None
    parts_said: list[Mention] = []
    flushed_parts: list[Mention] = []
    taken_back: Draft | None = None  # a step "that's wrong" took back: the next sentence may correct it

    def flush() -> None:
        nonlocal cur
        keep = cur.part is not None or (cur.target is not None and bool(placing(cur.verbs)))
        keep = keep or (vague and cur.deictic and bool(placing(cur.verbs)))
        bare = cur.part is not None and not cur.part.feats and not cur.part.words and cur.part.rel is None
        bare = bare and referent(grounding, cur.part) is None
        if cur.target is None and bare and not vague:
            keep = False  # a bare "gear" with nowhere to go ("轮，这样就插好了": a misheard filler) says too little
        if bare and not cur.verbs and cur.target is not None and cur.target.fuzzy and not vague:
            keep = False  # nothing heard for sure: no verb, no particular part, a place only sounding like one
        unsure_place = cur.target is None or cur.target.fuzzy
        passing = cur.part is not None and unsure_place and not cur.verbs and not cur.pron and cur.unknown
        if cur.part is None and cur.target is not None and cur.target.fuzzy and not vague:
            keep = (
                False  # "schreib den Plan nach …" heard as "schieb … Stab": no part, and the place only sounds like one
            )
        if passing and not cur.handled and not vague and not cur.foreign:
            # "today we're assembling this little gearbox": a part named in passing. Not so the object of 把:
            # "把中翅轮跌在双层翅轮上面" does something to it, though Whisper misheard the verb (叠 → 跌).
            keep = False
        if cur.pron and cur.part is not None and any(same_part(grounding, cur.part, m) for m in flushed_parts):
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
            cur = Draft()
            return
        if keep:
            done.append(cur)
            if cur.part is not None:
                flushed_parts.append(cur.part)
        cur = Draft()

    def take_back(si: int, own: bool) -> None:
        """Drop what sentence ``si`` said (``own``), or else the step said just before it."""
        nonlocal cur, taken_back

        def pop() -> Draft:
            d = done.pop()
            flushed_parts[:] = [m for m in flushed_parts if m is not d.part]
            return d

        if own:
            while done and done[-1].sentences and min(done[-1].sentences) == si:
                pop()
            cur = Draft()
            return
        if cur.part is not None and cur.part_si < si and not cur.pron:
            cur = Draft()  # "Put the small gear. That's wrong.": the step not even finished
            return
        if cur.sentences and si in cur.sentences and not cur.last:
            cur = Draft()  # only a pronoun ("das ist falsch")
        if done and done[-1].sentences and max(done[-1].sentences) >= si - 1:
            taken_back = pop()

    for si, sentence in enumerate(sentences):
        evs = sentence.events
        if taken_back is not None:
            first = next((e for e in evs if e.kind in ("mention", "verb", "pron")), None)
            if first is not None and first.kind == "mention":
                done.append(taken_back)  # "That's wrong. The middle shaft.": a correction after all
            taken_back = None
            corr_next = first is not None and first.kind == "mention"
        else:
            corr_next = False
        if discourse.about_error(evs) or _enumeration(sentence, grounding):
            continue  # "a common mistake is …"; "here we have the large gear, the double gear and …"
        skip = discourse.skipped(evs, sentence.language)
        wrong_at = discourse.retraction(evs)
        prep: str | None = None
        neg, corr = False, corr_next
        negated: Mention | None = None
        prev_side = False
        placed: list[str] = []
        before: Draft | None = None  # the anchor of "before that"
        before_used = False
        in_before = in_after = False  # inside a "before …" / "after …" clause
        said_own = False
        prev_kind = ""
        clause_verb = False  # a verb in this clause
        boundary = False  # a comma or "then" since the part was named
        carried_verbs = set(cur.verbs)  # what the step carried over from earlier sentences was said to do
        for ei, ev in enumerate(evs):
            kind, prev_kind = ev.kind, (evs[ei - 1].kind if ei else "")
            if ei in skip:
                if kind == "mention" and ev.mention is not None and not is_fixed(grounding, ev.mention):
                    last_part = ev.mention  # "I turn the medium gear … it meshes": "it" is still that gear
                continue
            if ei == wrong_at:
                take_back(si, said_own)
                break
            if kind == "order":
                corr = False  # "wait, before that …": a step was left out, nothing said is replaced
            if kind == "order" and ev.value == "after":
                in_after = not discourse.pronominal(evs, ei)  # "after that" is only "then"
                prep = None
                continue
            if kind == "order":
                if discourse.anaphoric_before(evs, ei, sentence.language):
                    if cur.part is not None or cur.target is not None:
                        flush()  # "mesh X with Y, but first …": X's step is the anchor
                    before = done[-1] if done else None
                elif ev.value == "before_post":
                    cur.later = bool(cur.sentences) and si in cur.sentences  # 在盖上盖板之前，…
                else:
                    in_before = True
                prep = None
                continue
            if kind == "pron" and prev_kind == "order" and evs[ei - 1].value in ("before", "after"):
                continue  # the "that" of "before that"
            if kind == "verb":
                clause_verb = True
                prep = None  # "going to take X": a preposition before a verb is no place phrase
                cur.verbs.add(ev.value)
                cur.sentences.append(si)
            elif kind == "prep":
                if ev.value == "ofpost" and placed:
                    # Chinese "X上的Y": X only locates Y
                    slot = placed.pop()
                    setattr(cur, slot, None)
                else:
                    prep = ev.value
            elif kind == "pron":
                earlier = next((m for m in reversed(parts_said) if not same_part(grounding, m, cur.part)), None)
                if prep in ("target", "with") and cur.part is not None and cur.target is None and earlier is not None:
                    cur.target, cur.last = earlier, "target"  # "put the medium gear onto it"
                    cur.sentences.append(si)
                elif cur.part is None:
                    cur.part, cur.pron = last_part, last_part is not None
                    cur.deictic = last_part is None
                    cur.sentences.append(si)
                    cur.part_si = si
                    if before is not None and cur.earlier is None:
                        cur.earlier = before
                prep = None
            elif kind == "corr":
                corr, neg = True, False
                clause_verb = False
            elif kind == "neg":
                neg = True
            elif kind == "seq":
                boundary = True
                if before_used:
                    before = None  # "在那之前…，之后…": the told-out-of-order part is over
            elif kind in ("punct", "conj"):
                prep = None
                if kind == "punct":
                    boundary = True
                    in_before = in_after = False
                    if cur.part_clause:
                        cur.part_clause, cur.unknown = False, ev.number
                    if corr and (clause_verb or ev.number):
                        corr = False  # "等一下，我的电话响了": a clause of its own came between, no correction follows
                    clause_verb = False
                    if neg and negated is None:
                        corr, neg = True, False
            elif kind == "noise":
                prep = None
            elif kind == "edit" and ev.value == "delete":
                # "remove the big gear", "lösche …", "删除…": asked for, but no skill does it; drafted so that the
                # feasibility check drops it with a diagnostic instead of the part being read as some other step
                cur.foreign = cur.foreign or ev.text
                cur.sentences.append(si)
                prep = None
            elif kind == "mention" and ev.mention is not None:
                m = ev.mention
                if prep in ("source", "of") or (prev_side and sentence_language_genitive(prep)):
                    prep, prev_side = None, False
                    continue
                said_own = True
                prev_side = m.side
                if m.rel is not None and m.rel.pronoun:  # "next to it": the part said before this step's own
                    it = next((x for x in reversed(parts_said) if not same_part(grounding, x, cur.part)), None)
                    m = replace(m, rel=replace(m.rel, landmark=it, pronoun=False))
                if (m.side or prep == "with") and m.head is None and m.rel is None and cur.last:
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
                    slot = corrected_slot(grounding, m, prep, cur)
                    old = getattr(cur, slot) if slot in ("part", "target") else None
                    if m.head is None and old is not None:
                        m = m.with_head(old.head)
                    if slot == "new":
                        slot = "part"
                    setattr(cur, slot, m)
                    corr = False
                elif apposition(grounding, cur, m, prev_kind, prep):
                    slot = "part"  # "the last one, the cover plate, …": the same thing, named better
                    cur.part = m
                else:
                    slot = role(grounding, m, prep, cur, si)
                    if slot == "target" and prep is None and boundary and not is_fixed(grounding, m):
                        slot = "new"  # "the small gear, then the big gear": a part given no place is another step's
                    if slot == "same":
                        if cur.part is not None and cur.part.head is None and m.head is not None:
                            cur.part = m  # "the big one … the big gear": the part named again, not its place
                        prep = None
                        continue
                    if slot == "new" or (slot == "part" and cur.part is not None and not cur.pron):
                        moved = cur.verbs - carried_verbs if cur.part_si < si else set()
                        cur.verbs -= (
                            moved  # "… this little gearbox. | I grab the biggest gear": the verb is the new one's
                        )
                        flush()
                        cur.verbs |= moved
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
                        cur.handled = prep == "obj"
                cur.last = slot
                placed.append(slot)
                cur.sentences.append(si)
                if slot == "part":
                    last_part = cur.part
                    parts_said.append(m)
                    cur.part_si, cur.part_clause = si, True
                    boundary = False
                if before is not None and cur.earlier is None:
                    cur.earlier, before_used = before, True
                if in_before:
                    cur.later = True
                if in_after:
                    cur.sooner = True
                prep = None
                negated = None
        # end of sentence
        if cur.part is not None and (cur.target is not None or cur.foreign):
            flush()
        elif cur.part is not None and not cur.pron:
            if placing(cur.verbs) - {"put"}:
                flush()
        elif cur.part is not None or cur.target is not None or cur.deictic:
            if (cur.target is not None or (vague and cur.deictic)) and placing(cur.verbs):
                flush()
            else:
                cur = Draft()
        else:
            cur = Draft()
    flush()
    return [d.frozen(times) for d in discourse.reorder(done)]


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


def sentence_language_genitive(prep: str | None) -> bool:
    """A phrase right after "… side" with no preposition of its own is a genitive ("der Grundplatte")."""
    return prep is None
