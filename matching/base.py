"""The matcher interface and the one-to-one assignment every matcher ends with.

A matcher scores each (mask, part name) pair; :func:`assign` turns the scores into a one-to-one
:class:`schemas.MatchResult` with the Hungarian algorithm, reviewer constraints enforced as hard
pairs. Constraints are ``{mask number: part name}`` fixed by a reviewer.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from matching.errors import MatchError
from schemas.match import MaskMatch, MatchResult
from schemas.scene import Scene

if TYPE_CHECKING:
    from matching.detect import Detection


class Matcher(Protocol):
    """Anything that matches numbered masks to the scene's part names."""

    name: str

    def match(self, detection: Detection, scene: Scene, constraints: Mapping[int, str]) -> MatchResult:
        """A one-to-one assignment of the detection's masks to part names honouring ``constraints``."""
        ...


def part_names(scene: Scene) -> tuple[str, ...]:
    """The names a mask can be matched to: the scene's movable parts, in spec order."""
    return scene.ids("part")


def check_constraints(constraints: Mapping[int, str], masks: Sequence[int], names: Sequence[str]) -> None:
    """Raise :class:`MatchError` unless every constraint names a known mask and part, one-to-one."""
    for mask, name in constraints.items():
        if mask not in masks:
            raise MatchError(f"constraint names mask {mask}, which does not exist; masks: {list(masks)}")
        if name not in names:
            raise MatchError(
                f"constraint names {name!r} for mask {mask}, not a part of the scene; parts: {list(names)}"
            )
    values = list(constraints.values())
    dup = sorted({n for n in values if values.count(n) > 1})
    if dup:
        raise MatchError(f"constraints give {dup} to two masks: {dict(constraints)}")


def assign(
    probs: NDArray[np.floating],
    masks: Sequence[int],
    names: Sequence[str],
    constraints: Mapping[int, str],
    *,
    matcher: str,
    round: int = 0,
    none: NDArray[np.floating] | None = None,
) -> MatchResult:
    """Hungarian assignment maximising the summed log-probability; constrained pairs are forced.

    ``probs[i, j]`` is the matcher's probability that mask ``masks[i]`` shows part ``names[j]``.
    With more masks than names, the least likely masks stay unmatched (and vice versa). ``none[i]``, from
    a matcher that knows masks of no part (a distractor), is the probability that mask ``i`` shows none:
    every part is still given a mask, and the masks left over are the likeliest distractors (the whole
    view's likelihood counts both the names given and the masks left unnamed).
    """
    from scipy.optimize import linear_sum_assignment

    check_constraints(constraints, masks, names)
    p = np.clip(np.asarray(probs, float), 1e-9, 1.0)
    if p.shape != (len(masks), len(names)):
        raise MatchError(f"score matrix {p.shape} does not fit {len(masks)} masks × {len(names)} names")
    cost = -np.log(p)
    if none is not None:
        if np.shape(none) != (len(masks),):
            raise MatchError(f"none scores {np.shape(none)} do not fit {len(masks)} masks")
        cost = cost + np.log(np.clip(np.asarray(none, float), 1e-9, 1.0))[:, None]
    forbidden = 1e6
    for mask, name in constraints.items():
        i, j = list(masks).index(mask), list(names).index(name)
        cost[i, :] = forbidden
        cost[:, j] = forbidden
        cost[i, j] = 0.0
    rows, cols = linear_sum_assignment(cost)
    pairs = []
    for i, j in zip(rows, cols, strict=True):
        score = 1.0 if masks[i] in constraints else float(p[i, j])
        pairs.append(MaskMatch(mask=int(masks[i]), name=names[j], score=round_score(score)))
    pairs.sort(key=lambda m: m.mask)
    result = MatchResult(pairs=tuple(pairs), matcher=matcher, round=round)
    got = result.as_dict()
    broken = {m: n for m, n in constraints.items() if got.get(m) != n}
    if broken:  # cannot happen with a feasible constraint set; kept as a guard
        raise MatchError(f"assignment violates reviewer constraints {broken}")
    return result


def round_score(score: float) -> float:
    """A score clipped to [0, 1] with 4 decimals (for tables and JSON)."""
    return float(min(1.0, max(0.0, round(score, 4))))
