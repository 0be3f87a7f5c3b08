"""A person's (or a policy's) verdict at a review point."""

from __future__ import annotations

from datetime import datetime

from schemas.base import Frozen


class Review(Frozen):
    """Approve, or send feedback for one refinement round."""

    stage: str
    approved: bool
    feedback: str = ""
    reviewer: str = "auto"
    time: datetime
