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
    reader = _EventReader(tokens, language, mode)
    for i, tok in enumerate(tokens):
        reader.token(i, tok)
    reader.close()
    return reader.out


class _EventReader:
    """Tokens to events, left to right: a noun phrase grows until a word ends it."""

    def __init__(self, tokens: Sequence[Token], language: Language, mode: Mode) -> None:
        self.tokens, self.language, self.mode = tokens, language, mode
        self.out: list[Event] = []
        self.cur: _Phrase | None = None
        self.unknown = 0  # words no entry knew since the last clause boundary

    def close(self) -> None:
        """End the noun phrase being built (a bare "那个" in Chinese points, like a pronoun)."""
        cur = self.cur
        if cur is not None:
            m = cur.mention()
            if m.head is None and cur.one and not m.feats and not m.words:
                if self.language == "zh":
                    self.out.append(Event("pron"))
            elif not m.empty:
                self.out.append(Event("mention", mention=m))
        self.cur = None

    def phrase(self, closing_head: bool = False) -> _Phrase:
        """The phrase being built, a new one if none (``closing_head``: a phrase that has its noun ends first)."""
        if closing_head and self.cur is not None and self.cur.head is not None:
            self.close()
        if self.cur is None:
            self.cur = _Phrase()
        return self.cur

    def token(self, i: int, tok: Token) -> None:
        """Read one token: into the phrase being built, or as an event of its own."""
        if tok.punct:
            self.close()  # a clause boundary counts the words before it that no entry knew ("我的电话响了")
            self.out.append(Event("punct", "end" if tok.sentence_end else ",", number=self.unknown))
            self.unknown = 0
        elif not (self._feedback_word(i, tok) or self._in_phrase(i, tok)):
            self._other(tok)

    def _feedback_word(self, i: int, tok: Token) -> bool:
        """In feedback, "step", "delete", "last" … are events, unless they are part of a noun phrase."""
        head, ordinal = tok.tag("head"), tok.tag("ord")
        if (
            self.mode != "feedback"
            or not tok.tag("edit", "where", "step")
            or (head and head.value != "one")
            or (ordinal and _before_phrase(self.tokens, i, self.language))
        ):
            return False
        self.close()
        t = tok.tag(*_FEEDBACK)
        assert t is not None
        self.out.append(Event(t.kind, t.value))  # type: ignore[arg-type]
        return True

    def _in_phrase(self, i: int, tok: Token) -> bool:
        """A noun, "one", an index or a modifier: the noun phrase grows (or a new one starts)."""
        head, num, ordinal, feat = tok.tag("head"), tok.tag("num"), tok.tag("ord"), tok.tag("feat")
        cur = self.cur
        if num and cur is not None and cur.after_head and not _preposition(self.tokens, i):
            cur.feats.append(num.feats)  # "shaft two"
            cur.texts.append(tok.text)
            cur.after_head = False
        elif head and head.value != "one":
            if cur is not None and cur.head is not None and (cur.head != head.value or not cur.after_head):
                self.close()
            p = self.phrase()
            p.head = head.value
            if head.feats:
                p.feats.append(head.feats)
            p.texts.append(tok.text)
            p.fuzzy = p.fuzzy or tok.fuzzy
            p.after_head = True
        elif head and (num is None or (cur is not None and (cur.feats or cur.words))):
            p = self.phrase(closing_head=True)  # "the little one"
            p.one = True
            p.texts.append(tok.text)
            p.after_head = False
        elif ordinal and _before_phrase(self.tokens, i, self.language):
            p = self.phrase(closing_head=True)  # "the first shaft": an index
            p.feats.append(ordinal.feats)
            p.texts.append(tok.text)
        elif ordinal:
            self.close()  # "First, …": a sequencing word (in feedback, a step number)
            ordinal_event = Event("num", "ord", number=ordinal.number)  # in feedback: "second" (a place in the plan)
            self.out.append(ordinal_event if self.mode == "feedback" else Event("seq"))
        elif feat:
            p = self.phrase(closing_head=True)
            p.feats.append(feat.feats)
            p.texts.append(tok.text)
            p.fuzzy = p.fuzzy or tok.fuzzy
            p.after_head = False
        else:
            return False
        return True

    def _other(self, tok: Token) -> None:
        """Any other word: a count, "darauf", a side, an unknown word, a filler, or an event of its own."""
        cur = self.cur
        generic = tok.tag(*(_FEEDBACK if self.mode == "feedback" else _GENERIC))
        if tok.tag("num") and generic is None:
            self.close()
            num = tok.tag("num")
            if self.mode == "feedback" and num is not None:
                self.out.append(Event("num", number=num.number))
            return  # a count before a head ("three shafts") says nothing about which one
        if tok.has("pron", "target") and generic is not None and generic.kind in ("prep", "pron"):
            self.close()  # German "darauf", "darin": onto it, into it
            self.out += [Event("prep", "target"), Event("pron")]
            return
        side = tok.tag("side")
        if side and cur is not None and generic is side:
            cur.side = True
            cur.texts.append(tok.text)
            self.close()
            return
        if not tok.tags:
            self.unknown += 1 if tok.text.isalpha() else 0
            if cur is not None and cur.head is None:
                cur.words.append(tok.text)
                cur.texts.append(tok.text)
            else:
                self.close()
            return
        if generic is None:  # only "stop" meanings: articles, fillers, classifiers
            if cur is not None and cur.head is not None and not tok.has("stop", "cls"):
                self.close()  # "gear number 3" keeps its number
            elif cur is not None and (cur.feats or cur.words) and tok.has("stop", "art"):
                self.close()  # "auf die mittlere | das Doppelzahnrad": an article starts a new phrase
            return
        self.close()
        self.out.append(Event(generic.kind, generic.value, text=tok.text))  # type: ignore[arg-type]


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
