"""Refinement rounds: a reviewer fixes the detection and supplies correct pairs, which become hard constraints.

Round 0 matches with no constraints (or with ones already given). Each further round the reviewer
looks at the current result and returns :class:`~matching.feedback.MatchFeedback`: detection edits
(add a missed part at a pixel, merge masks, split one) and pairs ``{mask: name}``. The edits re-segment
the detection, the pairs join the constraints, and the matcher runs again. Empty feedback approves.

The simulated reviewer of the study reads the paper's protocol as: it sees what is wrong (from ground
truth) and corrects, per round, one thing (density ``"one"``) or several — up to ``multiple_pairs``
(3 of the 5 gearset parts by default) — at once (density ``"multiple"``). A detection error is fixed
first (a missed part is added at a pixel inside it; a part split over masks is merged), then wrong
pairs, chosen at random (seeded).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from matching.base import Matcher
from matching.detect import Detection
from matching.edits import apply_feedback
from matching.feedback import MatchFeedback
from matching.layouts import mask_truth
from schemas.match import DetectionEdit, MatchResult
from schemas.scene import Scene

Density = Literal["one", "multiple"]
DENSITIES: tuple[Density, ...] = ("one", "multiple")


class Reviewer(Protocol):
    """Anyone who corrects a match: returns what to fix, or nothing to approve."""

    def corrections(self, result: MatchResult, detection: Detection, round: int) -> MatchFeedback:
        """Detection edits and pairs ``{mask: name}`` the next round must apply (empty: approved)."""
        ...


@dataclass(frozen=True)
class Round:
    """One round's detection (as edited so far) and the match on it."""

    result: MatchResult
    detection: Detection


@dataclass(frozen=True)
class SimulatedReviewer:
    """Corrects from ground truth: the simulator's per-pixel part labels of the view."""

    labels: NDArray[np.int32] = field(repr=False)
    """Per pixel: index into ``names`` of the part seen there, negative elsewhere."""
    names: tuple[str, ...]
    density: Density
    multiple_pairs: int = 3
    seed: int = 0

    def truth(self, detection: Detection) -> dict[int, str | None]:
        """The part each mask shows (its majority label), ``None`` for a mask of no part."""
        return {m.number: mask_truth(self.labels, self.names, m.pixels) for m in detection.masks}

    def corrections(self, result: MatchResult, detection: Detection, round: int) -> MatchFeedback:
        """Detection fixes first, then wrong pairs with their true names (at random, seeded by round)."""
        budget = 1 if self.density == "one" else self.multiple_pairs
        truth = self.truth(detection)
        edits = self._edits(truth)[:budget]
        if edits:
            return MatchFeedback(edits=tuple(edits))
        got = result.as_dict()
        # a distractor's mask given a part's name is fixed by naming that part's own mask
        wrong = sorted(m for m, n in truth.items() if n is not None and got.get(m) != n)
        if not wrong:
            return MatchFeedback()
        rng = np.random.default_rng((self.seed, round))
        k = min(budget, len(wrong))
        picked = sorted(int(m) for m in rng.choice(wrong, size=k, replace=False))
        return MatchFeedback(pairs=tuple((m, str(truth[m])) for m in picked))

    def _edits(self, truth: Mapping[int, str | None]) -> list[DetectionEdit]:
        out: list[DetectionEdit] = []
        for k, name in enumerate(self.names):
            masks = sorted(m for m, n in truth.items() if n == name)
            if len(masks) > 1:
                out.append(DetectionEdit(kind="merge", masks=tuple(masks), name=name))
            elif not masks:
                point = _inside(self.labels == k)
                if point is not None:
                    out.append(DetectionEdit(kind="add", point=point, name=name))
        return out


def _inside(region: NDArray[np.bool_]) -> tuple[int, int] | None:
    """The pixel deepest inside a region (where a person would click), ``None`` for an empty one."""
    if not region.any():
        return None
    dist = cv2.distanceTransform(region.astype(np.uint8), cv2.DIST_L2, 5)
    y, x = np.unravel_index(int(np.argmax(dist)), dist.shape)
    return int(x), int(y)


def refine(
    matcher: Matcher,
    detection: Detection,
    scene: Scene,
    reviewer: Reviewer,
    rounds: int,
    constraints: Mapping[int, str] | None = None,
) -> list[Round]:
    """Rounds 0, 1, …, ``rounds`` (an approved match is repeated unchanged)."""
    fixed = dict(constraints or {})
    result = matcher.match(detection, scene, fixed)
    history = [Round(result, detection)]
    for r in range(1, rounds + 1):
        asked = reviewer.corrections(result, detection, r)
        if asked:  # a later correction wins over an earlier pair for the same mask or the same name
            detection, fixed = apply_feedback(detection, asked, scene, fixed)
            result = matcher.match(detection, scene, fixed)
        history.append(Round(result.model_copy(update={"round": r}), detection))
    return history
