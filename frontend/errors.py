"""Errors of the video front-end (decode, transcription, key frames), one class per bad-input kind.

Each kind has its own exit code so scripts can tell them apart; the CLI prints the message as one line.
"""

from __future__ import annotations

from schemas.errors import Video2BTError


class MediaError(Video2BTError):
    """Root of every error the front-end raises on purpose."""

    exit_code = 40


class NotMediaError(MediaError):
    """The file is not an audio or video file at all (or does not exist)."""

    exit_code = 41


class CorruptMediaError(MediaError):
    """The file looks like media but is truncated or damaged."""

    exit_code = 42


class NoAudioError(MediaError):
    """The file has no audio stream, so there is nothing to transcribe."""

    exit_code = 43


class SilentAudioError(MediaError):
    """The audio stream holds only silence (or nothing recognisable as speech)."""

    exit_code = 44


class NoVideoFramesError(MediaError):
    """The file has no video stream, or its video stream decodes to zero frames."""

    exit_code = 45


class UnsupportedLanguageError(MediaError):
    """The narration's language (detected or requested) is not one video2bt understands."""

    exit_code = 46


class ModelError(MediaError):
    """The speech model is missing, incomplete, or fails its checksum."""

    exit_code = 47


class KeyFrameSpecError(MediaError):
    """Manual key-frame times (``--at`` or the sidecar YAML) are malformed or outside the video."""

    exit_code = 48
