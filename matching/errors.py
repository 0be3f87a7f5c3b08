"""The error root of object matching (detection, matchers, review rounds)."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class MatchError(Video2BTError):
    """Masks could not be matched to object names (bad constraint, invalid answer, no model)."""

    exit_code = ExitCode.MATCH
