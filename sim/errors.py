"""The error root of the simulation; importable without MuJoCo (the ``setup`` command reports it)."""

from __future__ import annotations

from schemas.errors import ExitCode, Video2BTError


class SimError(Video2BTError):
    """The simulation could not be built, stepped or driven as asked."""

    exit_code = ExitCode.SIM
