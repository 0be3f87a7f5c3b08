"""The event trace of a run: sampled ticks, node status changes, disturbances, recoveries, replans, rollbacks."""

from __future__ import annotations

from dataclasses import dataclass, field

from bt.model import label
from schemas import Action, ExecutionEvent
from schemas.execution import EventKind


@dataclass
class Trace:
    """Collects :class:`schemas.ExecutionEvent` values; ``tick`` events only every ``sample_every`` ticks."""

    sample_every: int = 10
    events: list[ExecutionEvent] = field(default_factory=list)
    halted: dict[Action, float] = field(default_factory=dict)
    """actions halted (pre-empted) and not yet restarted, with the time of the halt"""

    def add(self, t: float, tick: int, kind: EventKind, detail: str = "", stage: int | None = None) -> None:
        """Record one event."""
        self.events.append(ExecutionEvent(t=max(t, 0.0), tick=tick, kind=kind, detail=detail, stage=stage))

    def tick(self, t: float, tick: int, stage: int, status: str, running: Action | None) -> None:
        """A sampled tick: the root status and the running action."""
        if tick % self.sample_every == 0:
            what = label(running) if running is not None else "-"
            self.add(t, tick, "tick", f"root {status}; running {what}", stage)

    def action(self, t: float, tick: int, stage: int, event: str, path: str, action: Action, reason: str) -> bool:
        """An action leaf changed status. Returns True when this start resumes a halted action (in-tree recovery)."""
        extra = f": {reason}" if reason else ""
        self.add(t, tick, "status", f"{event} {label(action)} @ {path}{extra}", stage)
        if event == "halt":
            self.halted[action] = t
            return False
        if event == "start" and action in self.halted:
            since = self.halted.pop(action)
            self.add(t, tick, "recovery", f"in-tree: {label(action)} resumed after {t - since:.2f}s", stage)
            return True
        return False
