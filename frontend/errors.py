"""Errors of the video front-end (decode, transcription, key frames), one class per bad-input kind.

Each kind has its own exit code so scripts can tell them apart; the CLI prints the message as one line.
"""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class MediaError(Video2BTError):
    """Root of every error the front-end raises on purpose."""

    exit_code = ExitCode.MEDIA


class NotMediaError(MediaError):
    """The file is not an audio or video file at all (or does not exist)."""

    exit_code = ExitCode.NOT_MEDIA


class CorruptMediaError(MediaError):
    """The file looks like media but is truncated or damaged."""

    exit_code = ExitCode.CORRUPT_MEDIA


class NoAudioError(MediaError):
    """The file has no audio stream, so there is nothing to transcribe."""

    exit_code = ExitCode.NO_AUDIO


class SilentAudioError(MediaError):
    """The audio stream holds only silence (or nothing recognisable as speech)."""

    exit_code = ExitCode.SILENT_AUDIO


class NoVideoFramesError(MediaError):
    """The file has no video stream, or its video stream decodes to zero frames."""

    exit_code = ExitCode.NO_VIDEO_FRAMES


class UnsupportedLanguageError(MediaError):
    """The narration's language (detected or requested) is not one video2bt understands."""

    exit_code = ExitCode.UNSUPPORTED_LANGUAGE


class ModelError(MediaError):
    """The speech model is missing, incomplete, or fails its checksum."""

    exit_code = ExitCode.SPEECH_MODEL


class KeyFrameSpecError(MediaError):
    """Manual key-frame times (``--at`` or the sidecar YAML) are malformed or outside the video."""

    exit_code = ExitCode.KEYFRAME_SPEC
