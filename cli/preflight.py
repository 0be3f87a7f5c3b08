"""Checks a command makes before it starts work that needs something only ``video2bt setup`` brings."""

from __future__ import annotations


def require_robot() -> None:
    """Find the Panda model now (user root, ../shared, the cache, or a download), not minutes into a run.

    Raises the one-line :class:`sim.errors.SimError` that names ``video2bt setup`` when it cannot be had.
    """
    from sim.menagerie import resolve_panda

    resolve_panda()
