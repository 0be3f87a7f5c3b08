"""The root of every error the planning package raises on purpose."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class PlanningError(Video2BTError):
    """Interpretation, refinement or synthesis could not produce a valid plan; the message says why."""

    exit_code = ExitCode.PLANNING
