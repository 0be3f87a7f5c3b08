"""A person's (or a policy's) verdict at a review point."""

from __future__ import annotations

from datetime import datetime

from schemas.base import Frozen

WITHDRAWN_BY = "video2bt rerun"
"""The reviewer of a withdrawal: ``video2bt rerun`` of a run that failed after feedback stores one, so that
the review the feedback answered is asked again instead of the feedback being replayed."""


class Review(Frozen):
    """Approve, or send feedback for one refinement round (or withdraw the review before it: :attr:`withdraws`)."""

    stage: str
    approved: bool
    feedback: str = ""
    reviewer: str = "auto"
    time: datetime

    @property
    def withdraws(self) -> bool:
        """True for a withdrawal record: the stage's review before it no longer counts (it is asked again)."""
        return self.reviewer == WITHDRAWN_BY and not self.approved and self.feedback.startswith("withdrawn")


def answered(reviews: list[tuple[int, Review]], stage: str) -> list[tuple[int, Review]]:
    """The reviews of ``stage`` that still count, in order: each withdrawal removes the review before it.

    Their positions are the stage's review rounds (0, 1, …) as the flow asks them; the stored round numbers
    only keep the records apart.
    """
    out: list[tuple[int, Review]] = []
    for n, review in sorted(((n, r) for n, r in reviews if r.stage == stage), key=lambda nr: nr[0]):
        if review.withdraws:
            if out:
                out.pop()
        else:
            out.append((n, review))
    return out
