"""Where the Menagerie Panda comes from: the user's ``MENAGERIE_ROOT``, ``../shared``, or the package cache.

Order: ``MENAGERIE_ROOT`` when the user set it (it must then hold ``franka_emika_panda/``); else the
offline copy in ``../shared/menagerie`` next to the repository (the development machines); else
``mujoco_menagerie``'s own cache, downloading into it on first use. The ``../shared`` copy is handed to
the package as an explicit :class:`mujoco_menagerie.Cache` root, never through ``os.environ``: a
user's environment stays as they set it, and child processes resolve the same way on their own.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco_menagerie

from sim.errors import SimError

PANDA = "franka_emika_panda"
"""The Menagerie robot the gearset world uses."""
PANDA_ENTRY = "panda"
"""Its entry point: the arm with the hand, no scene."""

SHARED_MENAGERIE = Path(__file__).resolve().parents[2] / "shared" / "menagerie"
"""``../shared/menagerie`` next to the repository (present on the development machines only)."""

SourceKind = Literal["user", "shared", "cache", "download"]


@dataclass(frozen=True)
class PandaSource:
    """Where the Panda model was found: ``kind`` says how, ``path`` is its ``franka_emika_panda`` folder."""

    kind: SourceKind
    path: Path

    @property
    def xml(self) -> Path:
        """The entry point's MJCF file (``panda.xml``)."""
        return self.path / mujoco_menagerie.get(PANDA).entry(PANDA_ENTRY).file


def resolve_panda(progress: mujoco_menagerie.Progress | None = mujoco_menagerie.print_progress) -> PandaSource:
    """Find the Panda model, downloading it into the package cache when nothing else has it.

    ``progress`` receives the download's (name, bytes done, total) as in :func:`mujoco_menagerie.prefetch`.
    Raises :class:`SimError` (one line) when ``MENAGERIE_ROOT`` lacks the model or the download fails.
    """
    robot = mujoco_menagerie.get(PANDA)
    user = os.environ.get("MENAGERIE_ROOT")
    if user:
        root = Path(user).expanduser().resolve()
        if not (root / PANDA).is_dir():
            raise SimError(
                f"MENAGERIE_ROOT={root} has no {PANDA}/ folder; point MENAGERIE_ROOT at a Menagerie checkout, "
                "or unset it and run `video2bt setup` to download the model"
            )
        return PandaSource("user", mujoco_menagerie.Cache(root=root).resolve(robot, progress))
    if (SHARED_MENAGERIE / PANDA).is_dir():
        return PandaSource("shared", mujoco_menagerie.Cache(root=SHARED_MENAGERIE).resolve(robot, progress))
    cache = mujoco_menagerie.Cache()
    kind: SourceKind = "cache" if cache.is_cached(robot) else "download"
    try:
        path = cache.resolve(robot, progress)
    except (mujoco_menagerie.MenagerieError, OSError) as exc:  # OSError: an unwritable cache folder
        reason = " ".join(str(exc).split())  # the package's messages may wrap: the CLI prints one line
        raise SimError(
            f"the Menagerie Panda model ({PANDA}) is not in the cache {cache.dir} and could not be downloaded "
            f"({reason}); run `video2bt setup` with internet access, or set MENAGERIE_ROOT to a folder holding {PANDA}/"
        ) from None
    return PandaSource(kind, path)


def verify_panda(source: PandaSource) -> list[str]:
    """Files that are missing or changed: in the cache, against the digests recorded at download; elsewhere
    (a folder the package did not write, with no digests) only whether the entry point's MJCF is there."""
    if source.kind in ("user", "shared"):
        return [] if source.xml.is_file() else [source.xml.name]
    return mujoco_menagerie.Cache(dir=source.path.parent.parent).verify(mujoco_menagerie.get(PANDA))
