"""The root of every error the behaviour-tree package raises on purpose."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class BTError(Video2BTError):
    """A behaviour tree, plan or XML document is invalid, or a plan cannot be synthesized."""

    exit_code = ExitCode.BT
