"""Whether a finished draft is a step: the rules that drop talk with no step of its own.

A draft is kept when it has a part, or a place with a placing verb (with visual evidence at hand, a
placing verb and a pointing word too). It is dropped when it says too little for sure — a bare noun
with nowhere to go, a place that only sounds like one — when a part is only named in passing, or
when its pronoun names a part that already has its step.
"""

from __future__ import annotations

from collections.abc import Sequence

from planning.discourse import placing
from planning.draft import Draft, referent, same_part
from planning.grounding import Grounding
from planning.mention import Mention


def worth_keeping(cur: Draft, grounding: Grounding, vague: bool, flushed_parts: Sequence[Mention]) -> bool:
    """Whether ``cur`` is a step of its own (``vague``: visual evidence can say what the words leave open)."""
    keep = cur.part is not None or (cur.target is not None and bool(placing(cur.verbs)))
    keep = keep or (vague and cur.deictic and bool(placing(cur.verbs)))
    bare = cur.part is not None and not cur.part.feats and not cur.part.words and cur.part.rel is None
    bare = bare and referent(grounding, cur.part) is None
    if not vague and _says_too_little(cur, bare):
        return False
    unsure_place = cur.target is None or cur.target.fuzzy
    passing = cur.part is not None and unsure_place and not cur.verbs and not cur.pron and cur.unknown
    if passing and not cur.handled and not vague and not cur.foreign:
        # "today we're assembling this little gearbox": a part named in passing. Not so the object of 把:
        # "把中翅轮跌在双层翅轮上面" does something to it, though Whisper misheard the verb (叠 → 跌).
        return False
    if cur.pron and cur.part is not None and any(same_part(grounding, cur.part, m) for m in flushed_parts):
        return False  # "yeah, that one's in": the part already has its step
    return keep


def joins_previous(cur: Draft, done: Sequence[Draft]) -> bool:
    """A place with no part of its own right after a step with no place: that step's place
    ("中等大小的齿轮放上去" / "跟两层齿轮啮合")."""
    if cur.part is not None or cur.target is None or not done:
        return False
    last = done[-1]
    if last.target is not None or last.part is None or not cur.sentences or not last.sentences:
        return False
    return min(cur.sentences) - max(last.sentences) <= 1


def _says_too_little(cur: Draft, bare: bool) -> bool:
    """Nothing heard for sure, when no evidence can fill it in."""
    if cur.target is None:
        return bare  # a bare noun with nowhere to go ("轮，这样就插好了": a misheard filler)
    if not cur.target.fuzzy:
        return False
    # a place only sounding like one, with no verb and no particular part, or with no part at all
    # ("schreib den Plan nach …" heard as "schieb … Stab")
    return (bare and not cur.verbs) or cur.part is None
