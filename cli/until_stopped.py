"""Waiting in the foreground until Ctrl-C or SIGTERM, for the commands that serve something."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable


def until_stopped(check: Callable[[], None] = lambda: None, every_s: float = 0.5) -> None:
    """Return on SIGINT or SIGTERM (within ``every_s``); ``check`` runs every ``every_s`` and may raise to stop
    early (say, when the served process died). The previous signal handlers are restored."""
    stop = threading.Event()

    def _stop(*_: object) -> None:  # a signal handler: (signum, frame)
        stop.set()

    previous = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        while not stop.wait(every_s):
            check()
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
