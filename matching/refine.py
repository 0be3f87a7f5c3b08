"""Refinement rounds: a reviewer supplies correct pairs, which become hard constraints.

Round 0 matches with no constraints (or with ones already given). Each further round the
reviewer looks at the current result and returns pairs ``{mask: name}``; they join the
constraints and the matcher runs again. An empty answer approves the match.

The simulated reviewer of the study reads the paper's protocol as: it sees which pairs are
wrong (from ground truth) and corrects, per round, one wrong pair (density ``"one"``) or several
wrong pairs — up to ``multiple_pairs`` (3 of the 5 gearset parts by default) — at once (density
``"multiple"``), choosing which at random (seeded).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from matching.base import Matcher
from matching.detect import Detection
from schemas.match import MatchResult
from schemas.scene import Scene

Density = Literal["one", "multiple"]
DENSITIES: tuple[Density, ...] = ("one", "multiple")


class Reviewer(Protocol):
    """Anyone who corrects a match: returns pairs to fix, or nothing to approve."""

    def corrections(self, result: MatchResult, round: int) -> dict[int, str]:
        """Pairs ``{mask: name}`` the next round must keep (empty: approved)."""
        ...


@dataclass(frozen=True)
class SimulatedReviewer:
    """Corrects wrong pairs from ground truth, one or several per round."""

    truth: Mapping[int, str | None]
    density: Density
    multiple_pairs: int = 3
    seed: int = 0

    def corrections(self, result: MatchResult, round: int) -> dict[int, str]:
        """Pick wrong pairs (at random, seeded by ``seed`` and ``round``) and give their true names."""
        got = result.as_dict()
        owner: dict[str, int] = {}
        for m in sorted(self.truth):
            name = self.truth[m]
            if name is not None:
                owner.setdefault(name, m)  # a part split over two masks: only its first mask is corrected
        wrong = sorted(m for n, m in owner.items() if got.get(m) != n)
        if not wrong:
            return {}
        k = 1 if self.density == "one" else min(self.multiple_pairs, len(wrong))
        rng = np.random.default_rng((self.seed, round))
        picked = sorted(int(m) for m in rng.choice(wrong, size=k, replace=False))
        return {m: str(self.truth[m]) for m in picked}


def refine(
    matcher: Matcher,
    detection: Detection,
    scene: Scene,
    reviewer: Reviewer,
    rounds: int,
    constraints: Mapping[int, str] | None = None,
) -> list[MatchResult]:
    """Results after 0, 1, …, ``rounds`` review rounds (an approved match is repeated unchanged)."""
    fixed = dict(constraints or {})
    result = matcher.match(detection, scene, fixed)
    history = [result]
    for r in range(1, rounds + 1):
        pairs = reviewer.corrections(result, r)
        if pairs:
            # a later correction wins over an earlier pair for the same mask or the same name
            fixed = {m: n for m, n in fixed.items() if m not in pairs and n not in pairs.values()}
            fixed.update(pairs)
            result = matcher.match(detection, scene, fixed)
        result = result.model_copy(update={"round": r})
        history.append(result)
    return history
