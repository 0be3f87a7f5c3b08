"""Places a narration gives by counting or relative to another thing, folded into the mention they locate.

- An ordinal counted from a side: "the second shaft from the left", "die dritte Welle von rechts",
  "从左数第二根轴" → ``from_l:2`` / ``from_r:3`` (the last from the left is the first from the right).
- A place relative to a landmark: "the shaft next to the big gear", "to the left of the middle one",
  "rechts neben der mittleren", "zwischen den beiden anderen", "大齿轮旁边的那根轴", "中间那根轴右边的轴"
  → a :class:`~planning.mention.Relation` that grounding measures on the scene's geometry.
"""

from __future__ import annotations

from planning.events import Event
from planning.mention import Mention, Relation
from schemas import Language


def fold(evs: list[Event], language: Language) -> list[Event]:
    """A sentence's events with counted and relative places folded into the mentions they locate."""
    return _relations(_counted(evs, language), language)


def side_of(m: Mention | None) -> str | None:
    """``l`` / ``r`` when a mention is nothing but a side ("the left", "links", "右边")."""
    if m is None or m.head is not None or m.words or m.side or m.rel is not None or len(m.feats) != 1:
        return None
    sides = {f[4:] for f in m.feats[0] if f in ("pos:l", "pos:r")}
    return sides.pop() if len(sides) == 1 and len(m.feats[0]) == 1 else None


def _ordinal(m: Mention | None) -> int | None:
    """The ordinal of a mention (-1 for "last"), if it has one."""
    if m is None:
        return None
    for alts in m.feats:
        if alts == frozenset({"rank:last"}):
            return -1
        if len(alts) == 1 and next(iter(alts)).startswith("idx:"):
            return int(next(iter(alts))[4:])
    return None


def _count_from(m: Mention, side: str, extra: Mention | None) -> Mention:
    """``m`` with its ordinal counted from ``side``: the second from the left is ``from_l:2``; the last from
    the left is the first from the right."""
    k = _ordinal(m)
    other = "r" if side == "l" else "l"
    feat = f"from_{other}:1" if k == -1 else f"from_{side}:{k}"
    feats = tuple(
        frozenset({feat})
        if alts == frozenset({"rank:last"}) or (len(alts) == 1 and next(iter(alts)).startswith("idx:"))
        else alts
        for alts in m.feats
    )
    text = f"{m.text} {extra.text}" if extra is not None else m.text
    return Mention(m.head, feats, m.words, text, m.side, m.fuzzy, m.rel, m.one)


def _counted(evs: list[Event], language: Language) -> list[Event]:
    """Fold "<ordinal> … from the <side>" (en/de) and "(从)<side>数/起<ordinal> …" (zh) into one mention."""
    out: list[Event] = []
    i = 0
    while i < len(evs):
        e = evs[i]
        nxt = evs[i + 1 : i + 3]
        if (
            language != "zh"
            and e.kind == "mention"
            and _ordinal(e.mention) is not None
            and len(nxt) == 2
            and (nxt[0].kind, nxt[0].value) == ("prep", "source")
            and side_of(nxt[1].mention)
        ):
            assert e.mention is not None
            side = side_of(nxt[1].mention)
            assert side is not None
            out.append(Event("mention", mention=_count_from(e.mention, side, nxt[1].mention)))
            i += 3
            continue
        if (
            e.kind == "count"
            and out
            and side_of(out[-1].mention)
            and nxt
            and nxt[0].kind == "mention"
            and _ordinal(nxt[0].mention) is not None
        ):
            side = side_of(out.pop().mention)
            assert side is not None and nxt[0].mention is not None
            if out and (out[-1].kind, out[-1].value) == ("prep", "source"):
                out.pop()  # 从
            out.append(Event("mention", mention=_count_from(nxt[0].mention, side, None)))
            i += 2
            continue
        out.append(e)
        i += 1
    return out


def _with_rel(m: Mention, rel: Relation, drop_first_feat: bool = False) -> Mention:
    feats = m.feats[1:] if drop_first_feat else m.feats
    return Mention(m.head, feats, m.words, m.text, m.side, m.fuzzy, rel, m.one)


def _attach(out: list[Event], rel: Relation) -> None:
    """Give a relation to the place phrase it follows ("on the shaft | next to …"), or make it a place of its
    own ("put the double gear | next to the big gear")."""
    prep_target = ("prep", "target")
    if (
        len(out) >= 3
        and (out[-1].kind, out[-1].value) == prep_target
        and out[-2].kind == "mention"
        and (out[-3].kind, out[-3].value) == prep_target
    ):
        out.pop()  # "on the shaft to the left of …": "to" only introduces the relation
    if out and out[-1].kind == "mention" and out[-1].mention is not None:
        before = out[-2] if len(out) >= 2 else None
        if before is None or (before.kind, before.value) == prep_target or before.kind in ("punct", "seq"):
            out[-1] = Event("mention", mention=_with_rel(out[-1].mention, rel))
            return
    if not out or (out[-1].kind, out[-1].value) != prep_target:
        out.append(Event("prep", "target"))
    out.append(Event("mention", mention=Mention(text=rel.kind, rel=rel)))


def _relations(evs: list[Event], language: Language) -> list[Event]:
    """Fold places given relative to another thing into the mention they locate (see the module docstring)."""
    out: list[Event] = []
    i = 0
    while i < len(evs):
        e = evs[i]
        nxt = evs[i + 1] if i + 1 < len(evs) else None
        if language == "zh":
            prev = out[-1].mention if out and out[-1].kind == "mention" else None
            if e.kind == "rel" and nxt is not None and nxt.mention is not None and out:
                if prev is not None and prev.head:
                    out[-1] = Event("mention", mention=_with_rel(nxt.mention, Relation(e.value, prev)))  # X旁边的Y
                    i += 2
                    continue
                if out[-1].kind == "pron":  # 它旁边的轴
                    out[-1] = Event("mention", mention=_with_rel(nxt.mention, Relation(e.value, pronoun=True)))
                    i += 2
                    continue
            first = e.mention.feats[0] if e.mention is not None and e.mention.feats else frozenset()
            m = e.mention
            same_kind = m is not None and (m.head == prev.head or (m.head is None and m.one)) if prev else False
            # 两个销中间的轴: a thing of another kind between two of a kind
            between_others = m is not None and m.head is not None and "pos:m" in first
            if prev is not None and prev.head and m is not None and (same_kind or between_others):
                kind = "between" if "pos:m" in first else side_of(Mention(feats=(first,)))
                if kind is not None:  # 中间那根轴右边的轴, 另外两根轴中间的那根
                    out[-1] = Event("mention", mention=_with_rel(m, Relation(kind, prev), True))
                    i += 1
                    continue
        elif e.kind == "rel":
            kind = e.value
            side = side_of(out[-1].mention) if out and out[-1].kind == "mention" else None
            if side is not None and kind == "next":
                out.pop()  # "rechts neben der mittleren": the nearest to the right
                kind = side
            landmark = nxt.mention if nxt is not None and nxt.kind == "mention" else None
            pronoun = nxt is not None and nxt.kind == "pron"
            i += 2 if landmark is not None or pronoun else 1
            if kind == "between":
                landmark = None  # the one with a neighbour on each side
                while i + 1 < len(evs) and evs[i].kind == "conj" and evs[i + 1].kind == "mention":
                    i += 2  # "between the big gear and the small one"
            _attach(out, Relation(kind, landmark, pronoun and kind != "between"))
            continue
        elif (
            e.kind == "mention"
            and side_of(e.mention)
            and nxt is not None
            and (nxt.kind, nxt.value) in (("prep", "of"), ("prep", "source"))
            and i + 2 < len(evs)
            and evs[i + 2].kind == "mention"
        ):
            side = side_of(e.mention)  # "to the left of the middle one", "links von der mittleren"
            assert side is not None
            _attach(out, Relation(side, evs[i + 2].mention))
            i += 3
            continue
        out.append(e)
        i += 1
    return out
