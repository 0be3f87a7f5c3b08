"""From tokens to events: noun phrases (mentions), verbs, prepositions and markers, in spoken order.

Mentions are built from modifiers and a head ("the little one", "shaft two", "最左边的轴"); an
ordinal is an index only right before a head ("the first shaft"), else a sequencing word ("First,
insert …"); a bare number before a head is a count ("三根轴"); in feedback, numbers and ordinals
name steps. Places counted from a side or given relative to another thing are folded into one
mention by :func:`planning.places.fold`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

from planning.mention import Mention
from planning.text import Token
from schemas import Language

EventKind = Literal[
    "mention",
    "verb",
    "prep",
    "pron",
    "corr",
    "neg",
    "seq",
    "punct",
    "noise",
    "step",
    "edit",
    "where",
    "num",
    "rel",
    "order",
    "conj",
    "count",
    "wrong",
]
Mode = Literal["narration", "feedback"]

_GENERIC: tuple[str, ...] = ("verb", "prep", "pron", "corr", "neg", "order", "rel", "conj", "count", "wrong")
_GENERIC += ("seq", "noise", "step", "edit", "where")
_FEEDBACK = ("edit", "where", "step", "verb", "prep", "pron", "corr", "neg", "seq", "noise")


@dataclass(frozen=True)
class Event:
    """One meaningful unit of a sentence, in spoken order."""

    kind: EventKind
    value: str = ""
    mention: Mention | None = None
    number: int = 0
    text: str = ""  # the words said, where a diagnostic names them ("delete" …)


@dataclass
class _Phrase:
    head: str | None = None
    one: bool = False
    feats: list[frozenset[str]] = field(default_factory=list)
    words: list[str] = field(default_factory=list)
    texts: list[str] = field(default_factory=list)
    side: bool = False
    fuzzy: bool = False
    after_head: bool = False

    def mention(self) -> Mention:
        return Mention(
            self.head, tuple(self.feats), tuple(self.words), " ".join(self.texts), self.side, self.fuzzy, one=self.one
        )


def events(tokens: Sequence[Token], language: Language, mode: Mode = "narration") -> list[Event]:
    """The events of a token sequence (one sentence or more)."""
    out: list[Event] = []
    cur: _Phrase | None = None
    unknown = 0

    def close() -> None:
        nonlocal cur
        if cur is not None:
            m = cur.mention()
            if m.head is None and cur.one and not m.feats and not m.words:
                if language == "zh":
                    out.append(Event("pron"))
            elif not m.empty:
                out.append(Event("mention", mention=m))
        cur = None

    def phrase() -> _Phrase:
        nonlocal cur
        if cur is None:
            cur = _Phrase()
        return cur

    for i, tok in enumerate(tokens):
        if tok.punct:
            close()  # a clause boundary counts the words before it that no entry knew ("我的电话响了")
            out.append(Event("punct", "end" if tok.sentence_end else ",", number=unknown))
            unknown = 0
            continue
        head, num, ordinal, feat = tok.tag("head"), tok.tag("num"), tok.tag("ord"), tok.tag("feat")
        if (
            mode == "feedback"
            and tok.tag("edit", "where", "step")
            and not (head and head.value != "one")
            and not (ordinal and _before_phrase(tokens, i, language))
        ):
            close()
            t = tok.tag(*_FEEDBACK)
            assert t is not None
            out.append(Event(t.kind, t.value))  # type: ignore[arg-type]
            continue
        if num and cur is not None and cur.after_head and not _preposition(tokens, i):
            cur.feats.append(num.feats)
            cur.texts.append(tok.text)
            cur.after_head = False
            continue
        if head and head.value != "one":
            if cur is not None and cur.head is not None and (cur.head != head.value or not cur.after_head):
                close()
            p = phrase()
            p.head = head.value
            if head.feats:
                p.feats.append(head.feats)
            p.texts.append(tok.text)
            p.fuzzy = p.fuzzy or tok.fuzzy
            p.after_head = True
            continue
        if head and (num is None or (cur is not None and (cur.feats or cur.words))):
            if cur is not None and cur.head is not None:
                close()
            p = phrase()
            p.one = True
            p.texts.append(tok.text)
            p.after_head = False
            continue
        if ordinal:
            if _before_phrase(tokens, i, language):
                if cur is not None and cur.head is not None:
                    close()
                p = phrase()
                p.feats.append(ordinal.feats)
                p.texts.append(tok.text)
                continue
            close()
            out.append(Event("num", number=ordinal.number) if mode == "feedback" else Event("seq"))
            continue
        if feat:
            if cur is not None and cur.head is not None:
                close()
            p = phrase()
            p.feats.append(feat.feats)
            p.texts.append(tok.text)
            p.fuzzy = p.fuzzy or tok.fuzzy
            p.after_head = False
            continue
        generic = tok.tag(*(_FEEDBACK if mode == "feedback" else _GENERIC))
        if num and generic is None:
            close()
            if mode == "feedback":
                out.append(Event("num", number=num.number))
            continue  # a count before a head ("three shafts") says nothing about which one
        if tok.has("pron", "target") and generic is not None and generic.kind in ("prep", "pron"):
            close()  # German "darauf", "darin": onto it, into it
            out += [Event("prep", "target"), Event("pron")]
            continue
        side = tok.tag("side")
        if side and cur is not None and generic is side:
            cur.side = True
            cur.texts.append(tok.text)
            close()
            continue
        if not tok.tags:
            unknown += 1 if tok.text.isalpha() else 0
            if cur is not None and cur.head is None:
                cur.words.append(tok.text)
                cur.texts.append(tok.text)
            else:
                close()
            continue
        if generic is None:  # only "stop" meanings: articles, fillers, classifiers
            if cur is not None and cur.head is not None and not tok.has("stop", "cls"):
                close()  # "gear number 3" keeps its number
            elif cur is not None and (cur.feats or cur.words) and tok.has("stop", "art"):
                close()  # "auf die mittlere | das Doppelzahnrad": an article starts a new phrase
            continue
        close()
        out.append(Event(generic.kind, generic.value, text=tok.text))  # type: ignore[arg-type]
    close()
    return out


def _before_phrase(tokens: Sequence[Token], i: int, language: Language) -> bool:
    """True when the ordinal at ``i`` directly precedes a head or modifier (an index, not "First, …")."""
    j = i + 1
    while language == "zh" and j < len(tokens) and tokens[j].has("stop", "cls"):
        j += 1
    if j >= len(tokens):
        return False
    nxt = tokens[j]
    if nxt.has("prep", "source") and language != "zh":  # "the second from the left"
        k = j + 1
        while k < len(tokens) and tokens[k].has("stop", "art"):
            k += 1
        return k < len(tokens) and _side_word(tokens[k])
    return bool(nxt.tag("feat") or (nxt.tag("head") and not nxt.tag("step")))


def _preposition(tokens: Sequence[Token], i: int) -> bool:
    """A number word that is also a preposition ("to") before a phrase is the preposition: "the shaft to the
    right of …", not "shaft two"."""
    if not tokens[i].tag("prep") or i + 1 >= len(tokens):
        return False
    nxt = tokens[i + 1]
    return bool(nxt.has("stop", "art") or nxt.tag("feat", "head", "pron", "num", "ord"))


def _side_word(tok: Token) -> bool:
    feat = tok.tag("feat")
    return feat is not None and bool(feat.feats & {"pos:l", "pos:r"}) and not feat.feats & {"pos:m"}


def mentions_in(tokens: Sequence[Token], language: Language) -> list[Mention]:
    """Just the noun phrases of a token sequence."""
    return [e.mention for e in events(tokens, language) if e.kind == "mention" and e.mention is not None]
