"""The root of every error the execution package raises on purpose."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class ExecutionError(Video2BTError):
    """A plan cannot be executed as asked (bad option, plan and assembly disagree, no simulator …).

    A run that starts and then fails is *not* an error: it ends with a report whose ``reason`` says why.
    """

    exit_code = ExitCode.EXECUTION
