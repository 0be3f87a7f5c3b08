"""Visual evidence from the key frames: which part moved, and where it came to rest, at what time.

The evidence stage (or a person) produces it; the planner may use it and never requires it. Evidence that
abstains (:attr:`VisualEvidence.used` False) is for the record only: :func:`usable` turns it into None.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from schemas.base import Frozen


class Movement(Frozen):
    """One observed manipulation: ``part`` moved between ``start_s`` and ``end_s`` and came to rest at
    ``target`` (None when it could not be told)."""

    start_s: float = Field(ge=0)
    end_s: float = Field(ge=0)
    part: str
    target: str | None = None
    confidence: float = Field(default=1.0, ge=0, le=1)


class CameraPose(Frozen):
    """A camera looking from ``position`` at ``target`` (world frame, m) with world z up and vertical field of view
    ``fovy`` (degrees)."""

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float = Field(gt=0, lt=180)


class VisualEvidence(Frozen):
    """All movements seen in a demonstration, in time order, and whether the video could be read at all.

    ``used`` False: the evidence abstains (the footage does not show the scene from a camera it can register,
    or its renders explain the frames poorly); ``movements`` is then empty and ``reason`` says why. ``camera`` is
    the named camera (``demo``, a scene viewpoint …) the footage was registered to, ``camera_pose`` the fitted
    pose (that camera's own, or a pose refined near it), ``fit_error`` how well the scene's fixed objects
    rendered from it explain the first settled frame (0: exactly; 1: not at all).
    """

    movements: tuple[Movement, ...] = ()
    source: str = ""
    used: bool = True
    camera: str | None = None
    camera_pose: CameraPose | None = None
    fit_error: float | None = Field(default=None, ge=0)
    reason: str = ""

    @model_validator(mode="after")
    def _abstains_empty(self) -> VisualEvidence:
        if not self.used and self.movements:
            raise ValueError(f"evidence that is not used carries no movements; got {len(self.movements)}")
        return self

    def summary(self) -> str:
        """One line for a reviewer: whether the evidence was used, from which camera, and why (or why not)."""
        head = "visual evidence used" if self.used else "visual evidence not used"
        if self.used and not self.reason:
            return f"{head}: {len(self.movements)} movement(s)"
        return f"{head}: {self.reason}" if self.reason else head

    def moved_parts(self) -> frozenset[str]:
        """Every part seen moving at least once."""
        return frozenset(m.part for m in self.movements)

    def near(self, start_s: float, end_s: float, slack_s: float = 2.0) -> tuple[Movement, ...]:
        """Movements that overlap ``[start_s - slack, end_s + slack]``, closest first."""
        lo, hi = start_s - slack_s, end_s + slack_s
        hits = [m for m in self.movements if m.end_s >= lo and m.start_s <= hi]
        centre = (start_s + end_s) / 2
        return tuple(sorted(hits, key=lambda m: abs((m.start_s + m.end_s) / 2 - centre)))


def usable(evidence: VisualEvidence | None) -> VisualEvidence | None:
    """The evidence a planner should get: None when there is none or it abstained (planning then reads the
    narration alone, exactly as without evidence)."""
    return evidence if evidence is not None and evidence.used else None
