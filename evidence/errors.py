"""The error root of visual evidence."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class EvidenceError(Video2BTError):
    """Visual evidence cannot be computed: unreadable video, unknown camera, bad settings."""

    exit_code = ExitCode.EVIDENCE
