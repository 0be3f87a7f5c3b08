"""The root of every error video2bt raises on purpose.

Each package family has its own root (``SpecError``, ``StoreError``, ``BTError`` …) that derives
from :class:`Video2BTError`, so the CLI can report any of them as one readable message.
"""


class Video2BTError(Exception):
    """An error with a message meant for the user: what was wrong, where, what to do."""

    exit_code: int = 1
