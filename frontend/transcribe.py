"""Offline multilingual transcription with faster-whisper, primed with the scene's vocabulary.

The pipeline, for 16 kHz mono audio:

1. reject silence; find the speech regions (energy above the noise floor, pauses ≥ 0.45 s split them);
2. detect the language (or take the forced one) and refuse anything but en / de / zh, or a doubtful guess;
3. decode it in chunks of ≤ 28 s cut at pauses, with word timestamps and the initial prompt built from
   the scene's names and aliases of its parts and fixed objects in that language, after a neutral lead-in
   (so the gearset's "shaft" is not heard as "chaff", 齿轮 not 尺轮);
4. drop words that fall in no speech region (hallucinated tails), and decode again only the speech
   regions no word covers (Whisper sometimes ends a window early when primed);
5. one segment per speech region, its start/end the region's (Whisper's own times drift by ~0.3 s);
   an improbable word right after a sentence end ("… hold. Thank you") is cut, and with priming a
   function word glued onto a scene word is split off ("aufwelle" → "auf Welle");
6. Chinese is written in Simplified characters with full-width punctuation.

Measured on the 15 shared narrations (mean WER en / de, CER zh): primed 0.9 % / 5.8 % / 7.7 % with the neutral
lead-in (1.7 % / 5.0 % / 6.8 % when it named gears and shafts), unprimed 2.6 % / 12.3 % / 12.5 %; language right
on 15/15; every sentence start within 0.7 s.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from frontend.errors import SilentAudioError, UnsupportedLanguageError
from frontend.speech_regions import Region, is_silent, speech_regions
from schemas.base import LANGUAGES, Language
from schemas.media import Segment, Transcript

if TYPE_CHECKING:
    from schemas.scene import Scene

SAMPLE_RATE = 16000
END_PAD_S = 0.3
"""Audio kept after the last speech region of a chunk: a window over trailing silence only hallucinates."""
CHUNK_S = 28.0
"""Longest stretch decoded in one go (Whisper's window is 30 s)."""
ProgressFn = Callable[[float, float], None]
"""Called with (seconds transcribed, total seconds)."""

_PROMPT_LEAD: dict[Language, str] = {
    "en": "Assembly narration. Parts: ",
    "de": "Erklärung einer Montage. Teile: ",
    "zh": "装配讲解。零件：",
}
"""What the prompt starts with, per language: words about narrating an assembly, none of which names a part or a
fixture of any assembly (those come from the scene, :func:`vocabulary`)."""
_PROMPT_SEP: dict[Language, str] = {"en": ", ", "de": ", ", "zh": "，"}
_PROMPT_END: dict[Language, str] = {"en": ".", "de": ".", "zh": "。"}


@dataclass(frozen=True)
class TranscribeOptions:
    """How to run the recogniser; the defaults are what the accuracy targets were measured with."""

    language: Language | None = None
    prime: bool = True
    beam_size: int = 5
    model_dir: Path | None = None


@dataclass(frozen=True)
class _Word:
    start: float
    end: float
    text: str
    probability: float = 1.0


def vocabulary(scene: Scene, language: Language) -> list[str]:
    """The scene's names for its parts and fixed objects in ``language`` (their aliases), in spec order."""
    names: list[str] = []
    for obj in scene.objects:
        if obj.kind not in ("part", "fixed"):
            continue
        for alias in obj.aliases.get(language, ()):
            if alias not in names:
                names.append(alias)
    return names


def vocabulary_prompt(scene: Scene, language: Language) -> str:
    """The initial prompt that primes Whisper with the scene's vocabulary in ``language``: a lead-in that names no
    part (:data:`_PROMPT_LEAD`), then the scene's own names (:func:`vocabulary`). Another language than en / de /
    zh is an :class:`UnsupportedLanguageError` naming the valid ones."""
    language = check_language(language)
    return _PROMPT_LEAD[language] + _PROMPT_SEP[language].join(vocabulary(scene, language)) + _PROMPT_END[language]


def check_language(language: str) -> Language:
    """``language`` as a supported code, else :class:`UnsupportedLanguageError` naming the valid ones."""
    for code in LANGUAGES:
        if language == code:
            return code
    raise UnsupportedLanguageError(f"language {language!r} is not supported; valid: {list(LANGUAGES)}")


MIN_LANGUAGE_PROBABILITY = 0.5
"""The least probability Whisper must give the language it detects. Not fitted to examples: 0.5 is
faster-whisper's own ``language_detection_threshold`` (the bound at which it accepts a detection), and
below it the other languages together are more likely than the one detected, so the guess is more likely
wrong than right. Measured: the 15 shared narrations and espeak-ng's en/de get 0.84-1.00; espeak-ng's
Russian is taken for English at 0.14 (accepted as English before this bound)."""


def detect_language(model: Any, audio: npt.NDArray[np.float32]) -> Language:
    """The spoken language of ``audio`` (first 30 s), refused unless it is en, de or zh and detected with a
    probability of at least :data:`MIN_LANGUAGE_PROBABILITY` (a doubtful guess fails now, not after a
    transcription in the wrong language)."""
    code, probability, _ = model.detect_language(audio)
    supported = ", ".join(LANGUAGES)
    if code not in LANGUAGES:
        raise UnsupportedLanguageError(
            f"the narration sounds like {code!r} (p={probability:.2f}), which is not supported; supported "
            f"languages: {supported} (if it is one of them, force it with --language)"
        )
    if probability < MIN_LANGUAGE_PROBABILITY:
        raise UnsupportedLanguageError(
            f"cannot tell the narration's language: it sounds most like {code!r}, but only with "
            f"p={probability:.2f} (< {MIN_LANGUAGE_PROBABILITY}); supported languages: {supported} "
            "(if it is one of them, force it with --language)"
        )
    return check_language(code)


def transcribe_audio(
    audio: npt.NDArray[np.float32],
    options: TranscribeOptions = TranscribeOptions(),
    *,
    scene: Scene | None = None,
    progress: ProgressFn | None = None,
) -> Transcript:
    """Transcribe 16 kHz mono float audio into a :class:`~schemas.media.Transcript`.

    Raises :class:`SilentAudioError` for silence (or audio in which nothing is recognised) and
    :class:`UnsupportedLanguageError` for a language other than en / de / zh.
    """
    from frontend.whisper_model import load_model, resolve_model_dir

    duration = len(audio) / SAMPLE_RATE
    if is_silent(audio):
        raise SilentAudioError(f"the audio ({duration:.1f} s) is silent: there is no narration to transcribe")
    regions = speech_regions(audio)
    if not regions:
        raise SilentAudioError(f"no speech found in {duration:.1f} s of audio")
    language = check_language(options.language) if options.language else None
    model_dir = resolve_model_dir(options.model_dir)
    model = load_model(model_dir)
    if language is None:
        language = detect_language(model, audio)
    prompt, known = None, {}
    if options.prime:
        from frontend.glued_words import scene_words
        from specs import load_scene

        scene = scene or load_scene()
        prompt, known = vocabulary_prompt(scene, language), scene_words(vocabulary(scene, language))
    words: list[_Word] = []
    for start, end in _chunks(regions, duration):  # ≤ 28 s each, cut at pauses: every chunk gets the prompt
        clip = audio[int(start * SAMPLE_RATE) : int(end * SAMPLE_RATE)]
        words += _decode(model, clip, language, prompt, options.beam_size, start, progress, duration)
    words = [w for w in words if _region_of(w, regions) is not None]
    for start, end in _uncovered_spans(words, regions, duration):
        clip = audio[int(start * SAMPLE_RATE) : int(end * SAMPLE_RATE)]
        words += [
            w
            for w in _decode(model, clip, language, prompt, options.beam_size, start, None, duration)
            if _region_of(w, regions) is not None
        ]
    if progress:
        progress(duration, duration)
    segments = _segments(words, regions, language, known)
    if not segments:
        raise SilentAudioError(f"no words were recognised in {duration:.1f} s of audio")
    return Transcript(language=language, segments=tuple(segments), model=model_dir.name)


def _decode(
    model: Any,
    audio: npt.NDArray[np.float32],
    language: Language,
    prompt: str | None,
    beam_size: int,
    offset: float,
    progress: ProgressFn | None,
    total: float,
) -> list[_Word]:
    segments, _ = model.transcribe(
        audio,
        language=language,
        beam_size=beam_size,
        vad_filter=False,
        word_timestamps=True,
        condition_on_previous_text=False,
        initial_prompt=prompt,
    )
    words: list[_Word] = []
    speech_end = len(audio) / SAMPLE_RATE - END_PAD_S
    for segment in segments:  # lazy: each further 30 s window is decoded only when asked for
        words += [_Word(w.start + offset, w.end + offset, w.word, w.probability) for w in segment.words or ()]
        if progress:
            progress(min(segment.end + offset, total), total)
        if segment.end >= speech_end - 0.5:  # the speech is done: a window over the rest only hallucinates
            break
    return words


def _chunks(regions: Sequence[Region], duration: float, longest: float = CHUNK_S) -> list[tuple[float, float]]:
    """Audio spans of consecutive speech regions, each at most ``longest`` s (a longer region stands alone)."""
    spans: list[tuple[float, float]] = []
    first = regions[0]
    last = regions[0]
    for region in regions[1:]:
        if region.end - first.start > longest:
            spans.append((first.start, last.end))
            first = region
        last = region
    spans.append((first.start, last.end))
    ends = [min(duration, b + END_PAD_S) for _, b in spans]
    return list(zip([0.0, *ends[:-1]], ends, strict=True))  # contiguous from 0: no speech is cut off


def _region_of(word: _Word, regions: Sequence[Region], early: float = 0.5, late: float = 0.08) -> int | None:
    """Index of the speech region a word belongs to, else None (the word is a hallucination).

    Whisper's word times run early by up to ~0.5 s, so a region reaches back ``early`` s; a word that
    starts later than ``late`` s before the region's energy offset is a hallucinated tail ("Thank you").
    """
    best, best_overlap = None, 0.0
    for i, region in enumerate(regions):
        overlap = min(word.end, region.end) - max(word.start, region.start - early)
        if overlap > best_overlap and word.start < region.end - late:
            best, best_overlap = i, overlap
    return best


def _uncovered_spans(words: Sequence[_Word], regions: Sequence[Region], duration: float) -> list[tuple[float, float]]:
    """Runs of speech regions that no word falls in, as audio spans to decode again (with 0.2 s margins)."""
    covered = {_region_of(w, regions) for w in words}
    spans: list[tuple[float, float]] = []
    run: list[Region] = []
    for i, region in enumerate([*regions, None]):
        if region is not None and i not in covered:
            run.append(region)
            continue
        if run:
            spans.append((max(0.0, run[0].start - 0.2), min(duration, run[-1].end + END_PAD_S)))
            run = []
    return spans


def _segments(
    words: Iterable[_Word], regions: Sequence[Region], language: Language, known: dict[str, str]
) -> list[Segment]:
    from frontend.glued_words import split_glued

    groups: dict[int, list[_Word]] = {}
    for word in sorted(words, key=lambda w: w.start):
        index = _region_of(word, regions)
        if index is not None:
            groups.setdefault(index, []).append(word)
    segments: list[Segment] = []
    for index in sorted(groups):
        text = split_glued("".join(w.text for w in _trim_tail(groups[index])).strip(), known, language)
        if language == "zh":
            from frontend.chinese import normalize_chinese

            text = normalize_chinese(text)
        if text:
            region = regions[index]
            segments.append(Segment(start=round(region.start, 2), end=round(region.end, 2), text=text))
    return segments


_SENTENCE_END = (".", "!", "?", "。", "！", "？")
TAIL_PROBABILITY = 0.1


def _trim_tail(words: list[_Word]) -> list[_Word]:
    """Words up to a hallucinated tail: an improbable word right after a sentence end ("… hold. Thank you.")."""
    for k in range(1, len(words)):
        if words[k].probability < TAIL_PROBABILITY and words[k - 1].text.strip().endswith(_SENTENCE_END):
            return words[:k]
    return words


def transcribe(
    path: Path | str,
    options: TranscribeOptions = TranscribeOptions(),
    *,
    scene: Scene | None = None,
    progress: ProgressFn | None = None,
) -> Transcript:
    """Transcribe the audio track of a video or an audio file (see :func:`transcribe_audio`)."""
    from frontend.media import decode_audio

    audio = decode_audio(path)
    return transcribe_audio(audio, options, scene=scene, progress=progress)


def stderr_progress(label: str, min_total_s: float = 60.0) -> ProgressFn:
    """A progress callback that writes ``label: 12.0/95.0 s (13 %)`` to stderr, for inputs of ≥ ``min_total_s``."""
    interactive = sys.stderr.isatty() and os.environ.get("TERM") != "dumb"
    last = [-1]

    def report(done: float, total: float) -> None:
        if total < min_total_s:
            return
        percent = int(100 * done / total) if total else 100
        if percent == last[0]:
            return
        last[0] = percent
        end = "\r" if interactive and percent < 100 else "\n"
        if interactive or percent % 10 == 0 or percent == 100:
            print(f"{label}: {done:.1f}/{total:.1f} s ({percent} %)", end=end, file=sys.stderr, flush=True)

    return report
