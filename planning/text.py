"""Normalise and tokenise narration into lexicon tags, tolerant of recognition errors.

English and German: words, stems (``inserted`` → ``insert``, ``linken`` → ``link``), split compounds
(``Doppelzahnrad``, ``aufwelle``), rejoined split words (``Zahn rad``), multi-word phrases, and a
phonetic fuzzy match for words no entry knows (``chaff`` → shaft). Chinese: Traditional characters
folded to Simplified, longest match over characters, and a toneless-pinyin match for homophones
that speech recognition writes (``尺轮`` → 齿轮, ``周`` → 轴).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from functools import lru_cache

from planning.lexicon import Tag
from planning.vocabulary import Vocabulary, fold
from schemas import Language

PUNCT = frozenset(",.;:!?—…，。！？、；：")
"""Punctuation kept as tokens: clause and sentence boundaries matter to the parser."""

SENTENCE_END = frozenset(".!?。！？;；")
SPACE_MARK = "，"
"""What a pause between Chinese phrases (a space in recognised text) reads as."""

_CONTENT = frozenset({"head", "feat", "verb", "num", "ord"})
_PLAIN = frozenset({"col:", "len:"})
_EN_SUFFIXES = ("ing", "ed", "es", "s", "d", "ly")
_DE_SUFFIXES = ("en", "er", "es", "em", "e", "n", "s", "st", "t", "et", "te", "ten", "est")


@dataclass(frozen=True)
class Token:
    """One word or phrase of the narration with every meaning the lexicon gives it."""

    text: str
    tags: tuple[Tag, ...] = ()
    fuzzy: bool = False

    @property
    def punct(self) -> bool:
        return self.text in PUNCT

    @property
    def sentence_end(self) -> bool:
        return self.text in SENTENCE_END

    def tag(self, *kinds: str) -> Tag | None:
        """The meaning of the first of these kinds that this token has (kinds in priority order)."""
        for kind in kinds:
            for t in self.tags:
                if t.kind == kind:
                    return t
        return None

    def has(self, kind: str, value: str | None = None) -> bool:
        return any(t.kind == kind and (value is None or t.value == value) for t in self.tags)


def _max_len(vocab: Vocabulary, language: Language) -> int:
    return vocab.memo(("longest", language), lambda: max(len(k) for k in vocab.table(language)))


def lookup(word: str, language: Language, vocab: Vocabulary) -> tuple[Tag, ...]:
    """Tags of one folded English/German word, trying stems when the word itself is unknown."""
    table = vocab.table(language)
    found = table.get((word,))
    if found:
        return found
    suffixes = _EN_SUFFIXES if language == "en" else _DE_SUFFIXES
    bases = [word, word[2:]] if language == "de" and word.startswith("ge") and len(word) > 5 else [word]
    for base in bases:
        for suffix in ("", *suffixes):
            if suffix and not base.endswith(suffix):
                continue
            stem = base[: len(base) - len(suffix)] if suffix else base
            if len(stem) < 2:
                continue
            doubled = stem[:-1] if len(stem) > 3 and stem[-1] == stem[-2] else None  # "slotted" → slot
            silent_e = stem + "e" if language == "en" and suffix in ("ing", "ed", "es") else None  # "placing" → place
            for candidate in (stem, doubled, silent_e):
                if candidate and (candidate,) in table:
                    return table[(candidate,)]
    if len(word) < 5:
        return ()  # a short unknown word is more often a misheard one than an inflection ("fast" is no "fassen")
    lemma = _lemma(word, language)
    return lookup(lemma, language, vocab) if lemma != word else ()


@lru_cache(maxsize=65536)
def _lemma(word: str, language: Language) -> str:
    """The dictionary form of an inflected word (took → take, hing → hängen, Räder → Rad), folded; simplemma's
    tables know the irregular forms no suffix rule finds."""
    import simplemma

    return fold(simplemma.lemmatize(word, lang=language))


def _content(tags: tuple[Tag, ...]) -> bool:
    return any(t.kind in _CONTENT for t in tags)


def _split_compound(word: str, language: Language, vocab: Vocabulary) -> list[str] | None:
    """Split an unknown joined word into known pieces (``aufwelle`` → auf + welle), fewest pieces first."""
    n = len(word)
    best: list[list[str] | None] = [None] * (n + 1)
    best[0] = []
    for end in range(1, n + 1):
        for start in range(max(0, end - 16), end):
            prev = best[start]
            piece = word[start:end]
            if prev is None or len(piece) < 2 or not lookup(piece, language, vocab):
                continue
            if len(piece) < 3 and not vocab.table(language).get((piece,)):
                continue
            if best[end] is None or len(prev) + 1 < len(best[end] or []):
                best[end] = [*prev, piece]
    pieces = best[n]
    # English joins few words: only pieces that all mean something ("layers" is no "lay" + "ers")
    test = all if language == "en" else any
    if pieces and len(pieces) > 1 and test(_content(lookup(p, language, vocab)) for p in pieces):
        return pieces
    # keep a known head or modifier at the end of an unknown compound (``antriebswelle`` → welle)
    for cut in range(1, n - 2):
        tail = word[cut:]
        if len(tail) >= 4 and any(t.kind == "head" for t in lookup(tail, language, vocab)):
            return [word[:cut], tail]
    return None


def phonetic(word: str) -> str:
    """A crude consonant skeleton for sound-alike words (``chaff`` and ``shaft`` come out close)."""
    w = word.lower()
    if w[:2] in ("wr", "kn", "gn", "ps"):
        w = w[1:]  # silent first letters: "write" sounds like "right"
    for a, b in (("sch", "S"), ("sh", "S"), ("ch", "S"), ("ph", "f"), ("ck", "k"), ("qu", "kw"), ("x", "ks")):
        w = w.replace(a, b)
    w = w.replace("gh", "")
    w = w.translate(
        str.maketrans(
            dict[str, str | int | None](
                {"c": "k", "z": "s", "v": "f", "w": "f", "d": "t", "b": "p", "g": "k", "j": "y"}
            )
        )
    )
    head, rest = w[:1], w[1:]
    rest = "".join(c for c in rest if c not in "aeiouyh")
    out = head
    for c in rest:
        if c != out[-1:]:
            out += c
    return out


def _fuzzy_targets(vocab: Vocabulary, language: Language) -> tuple[tuple[str, tuple[Tag, ...]], ...]:
    out = []
    for key, tags in vocab.table(language).items():
        if isinstance(key, tuple) and len(key) == 1 and key[0].isalpha():
            word = key[0]
            if all(t.kind == "feat" and all(f[:4] in _PLAIN for f in t.feats) for t in tags):
                continue  # everyday adjectives (long, grey) are heard right: a misheard word is no colour
            if (any(t.kind == "head" for t in tags) and len(word) >= 3) or (_content(tags) and len(word) >= 4):
                out.append((word, tags))
    # the scene's nouns first: on a tie a misheard word is a thing's name ("gir": gear, not grey)
    return tuple(sorted(out, key=lambda e: not any(t.kind == "head" for t in e[1])))


def fuzzy_lookup(word: str, language: Language, vocab: Vocabulary) -> tuple[Tag, ...]:
    """Tags of the content entry that sounds or looks most like an unknown word, if one is close."""
    if len(word) < 3 or not word.isalpha() or (language == "en" and word.endswith("ly")):
        return ()  # English adverbs ("snugly", "carefully") are never part names
    if len(word) >= 5 and _lemma(word, language) != word:
        return ()  # an inflected form the dictionary knows ("parked", "gewandert") was heard right, not misheard
    key = phonetic(word)
    best: tuple[Tag, ...] = ()
    best_score = 0.0
    for entry, tags in vocab.memo(("fuzzy", language), lambda: _fuzzy_targets(vocab, language)):
        if abs(len(entry) - len(word)) > 2:
            continue
        raw = difflib.SequenceMatcher(None, word, entry).ratio()
        sound = difflib.SequenceMatcher(None, key, phonetic(entry)).ratio()
        # spelled alike, or sounding alike and spelled at least half alike
        score = raw if raw >= 0.8 else (sound if raw >= 0.55 and sound >= 0.8 else 0.0)
        if score > best_score:
            best, best_score = tags, score
    return best


def tokenize(text: str, language: Language, vocab: Vocabulary) -> list[Token]:
    """Tokens of one text in one language (Chinese by characters, the others by words), read with ``vocab``."""
    if language == "zh":
        return _tokenize_zh(text, vocab)
    return _tokenize_words(text, language, vocab)


def _tokenize_words(text: str, language: Language, vocab: Vocabulary) -> list[Token]:
    table = vocab.table(language)
    folded = fold(text)
    if language == "de":  # "die 2. Welle": a digit ordinal after an article is no sentence end
        folded = re.sub(r"\b(der|die|das|den|dem|des)\s+(\d+)\.(?=\s*[a-z])", r"\1 \2 te", folded)
    raw = re.findall(r"[a-z]+|[0-9]+|[^\sa-z0-9]", folded)
    words: list[str] = []
    i = 0
    while i < len(raw):
        w = raw[i]
        nxt = raw[i + 1] if i + 1 < len(raw) else ""
        if w.isalnum() and nxt.isalnum() and not (w.isdigit() or nxt.isdigit()):
            joined = lookup(w + nxt, language, vocab)
            if _content(joined) and not (
                _content(lookup(w, language, vocab)) and _content(lookup(nxt, language, vocab))
            ):
                words.append(w + nxt)
                i += 2
                continue
        if w.isalpha() and not lookup(w, language, vocab) and len(w) >= 5:
            pieces = _split_compound(w, language, vocab)
            if pieces:
                words.extend(pieces)
                i += 1
                continue
        if w.isalnum() or w in PUNCT:
            words.append(w)
        i += 1
    tokens: list[Token] = []
    i = 0
    longest = _max_len(vocab, language)
    while i < len(words):
        w = words[i]
        if w in PUNCT:
            tokens.append(Token(w))
            i += 1
            continue
        for n in range(min(longest, len(words) - i), 1, -1):
            phrase = tuple(words[i : i + n])
            if phrase in table:
                tokens.append(Token(" ".join(phrase), table[phrase]))
                i += n
                break
        else:
            tags = lookup(w, language, vocab)
            if tags:
                tokens.append(Token(w, tags))
            else:
                fuzzy = fuzzy_lookup(w, language, vocab)
                tokens.append(Token(w, fuzzy, fuzzy=bool(fuzzy)))
            i += 1
    return tokens


def _cjk(c: str) -> bool:
    return "\u4e00" <= c <= "\u9fff"


@lru_cache(maxsize=1)
def _t2s() -> object:
    import opencc

    return opencc.OpenCC("t2s")


def simplified(text: str) -> str:
    """Chinese text in Simplified characters (speech recognition often writes Traditional ones)."""
    return str(_t2s().convert(text))  # type: ignore[attr-defined]


def _syllable(pinyin: str) -> str:
    s = pinyin.lower()
    for a, b in (("zh", "z"), ("ch", "c"), ("sh", "s")):
        if s.startswith(a):
            s = b + s[2:]
    return s[:-1] if s.endswith("ng") else s


@lru_cache(maxsize=4096)
def _char_syllable(char: str) -> str:
    from pypinyin import lazy_pinyin

    out = lazy_pinyin(char, errors="default")
    return _syllable(out[0]) if out else char


def _pinyin_index(vocab: Vocabulary) -> dict[tuple[str, ...], tuple[str, tuple[Tag, ...]]]:
    """Chinese entries by their toneless syllables. One-character entries only for the scene's nouns:
    a single syllable is too ambiguous for anything else."""
    index: dict[tuple[str, ...], tuple[str, tuple[Tag, ...]]] = {}
    single = vocab.heads("zh")
    for key, tags in vocab.table("zh").items():
        assert isinstance(key, str)
        if len(key) == 1 and key not in single:
            continue
        if not all("\u4e00" <= c <= "\u9fff" for c in key):
            continue
        syl = tuple(_char_syllable(c) for c in key)
        index.setdefault(syl, (key, tags))
    return index


def _has_unknown(chunk: str, table: dict[tuple[str, ...] | str, tuple[Tag, ...]], longest: int) -> bool:
    """True when reading ``chunk`` by exact entries leaves a character no entry covers (a likely mishearing)."""
    j = 0
    while j < len(chunk):
        n = next((n for n in range(min(longest, len(chunk) - j), 0, -1) if chunk[j : j + n] in table), 0)
        if n == 0:
            return True
        j += n
    return False


def _tokenize_zh(text: str, vocab: Vocabulary) -> list[Token]:
    table = vocab.table("zh")
    text = simplified(fold(text))
    longest = _max_len(vocab, "zh")
    index = vocab.memo(("pinyin", "zh"), lambda: _pinyin_index(vocab))
    tokens: list[Token] = []
    i = 0
    while i < len(text):
        c = text[i]
        if c in PUNCT or c in ",.":
            tokens.append(Token("，" if c in ",，、" else c))
            i += 1
            continue
        if c.isspace():
            # speech recognition writes a pause between two Chinese phrases as a space: a clause boundary
            if tokens and not tokens[-1].punct and i + 1 < len(text) and _cjk(text[i + 1]) and _cjk(text[i - 1]):
                tokens.append(Token(SPACE_MARK))
            i += 1
            continue
        exact = next((n for n in range(min(longest, len(text) - i), 0, -1) if text[i : i + n] in table), 0)
        sound, sound_key = 0, ""
        for n in range(min(longest, len(text) - i), exact, -1):
            chunk = text[i : i + n]
            if any(ch in PUNCT or ch.isspace() for ch in chunk):
                continue
            hit = index.get(tuple(_char_syllable(ch) for ch in chunk))
            if hit is not None and _has_unknown(chunk, table, longest):
                sound, sound_key = n, hit[0]
                break
        if sound > exact:
            tokens.append(Token(text[i : i + sound], table[sound_key], fuzzy=True))
            i += sound
        elif exact:
            tokens.append(Token(text[i : i + exact], table[text[i : i + exact]]))
            i += exact
        else:
            tokens.append(Token(c))
            i += 1
    return _modifier_homophones(tokens, vocab)


def _feature_syllables(vocab: Vocabulary) -> dict[str, tuple[Tag, ...]]:
    """One-character modifiers (大, 小, 中, 左, 右 …) by their toneless syllable."""
    out: dict[str, tuple[Tag, ...]] = {}
    for key, tags in vocab.table("zh").items():
        if isinstance(key, str) and len(key) == 1 and any(t.kind == "feat" for t in tags):
            out.setdefault(_char_syllable(key), tags)
    return out


def _modifier_homophones(tokens: list[Token], vocab: Vocabulary) -> list[Token]:
    """A one-character noun right before a noun of another kind is heard as the modifier it sounds like
    ("销翅轮" → 小齿轮: a shaft word before a gear word would make two nouns in a row)."""
    out = list(tokens)
    for i in range(len(out) - 1):
        tok, nxt = out[i], out[i + 1]
        head, following = tok.tag("head"), nxt.tag("head")
        if len(tok.text) != 1 or head is None or following is None or head.value in ("one", following.value):
            continue
        feat = vocab.memo(("syllables", "zh"), lambda: _feature_syllables(vocab)).get(_char_syllable(tok.text))
        if feat is not None:
            out[i] = Token(tok.text, feat, fuzzy=True)
    return out
