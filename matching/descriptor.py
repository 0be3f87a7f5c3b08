"""The descriptor baseline: measured size and shape against what the scene spec says, Hungarian.

Each part's expected footprint area, extents, height and share of stacked-layer points come from
its geometry in the scene spec; each mask's are measured from depth (:mod:`.features`). The cost of
a pair is a sum of normalised squared differences; probabilities are a softmax over parts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from matching.base import assign, part_names
from matching.detect import Detection
from matching.errors import MatchError
from matching.features import HIGH_LAYER, Shape, shape
from schemas.match import MatchResult
from schemas.scene import GearGeometry, PlateGeometry, Scene

SIGMA = {"log_area": 0.15, "log_major": 0.1, "log_minor": 0.1, "height": 0.003, "high_fraction": 0.12}
"""Tolerances of each feature (log ratios for sizes, metres for height)."""


def expected_shape(scene: Scene, name: str) -> Shape:
    """What :func:`.features.shape` should measure for an unoccluded part, from its spec geometry."""
    geo = scene.object(name).geometry
    if isinstance(geo, GearGeometry):
        tip = geo.radius + 2.0 * geo.radius / geo.teeth
        layers = [(geo.radius, geo.thickness), *((r, t) for r, t, _ in geo.layers)]
        height = sum(t for _, t in layers)
        high = 0.0
        if height > HIGH_LAYER and geo.layers:
            top = geo.layers[-1][0]
            high = (top / geo.radius) ** 2 / (1 + (top / geo.radius) ** 2)
        return Shape(math.pi * geo.radius**2, 2 * tip, 2 * tip, height, high)
    if isinstance(geo, PlateGeometry):
        sx, sy, sz = geo.size
        return Shape(sx * sy, max(sx, sy), min(sx, sy), sz, 0.0)
    raise MatchError(f"part {name!r} has shape {geo.shape!r}; the descriptor knows: gear, plate")


def pair_cost(observed: Shape, expected: Shape) -> float:
    """Normalised squared distance between a measured and an expected shape."""
    terms = {
        "log_area": math.log(max(observed.area, 1e-6) / expected.area),
        "log_major": math.log(max(observed.major, 1e-4) / expected.major),
        "log_minor": math.log(max(observed.minor, 1e-4) / expected.minor),
        "height": observed.height - expected.height,
        "high_fraction": observed.high_fraction - expected.high_fraction,
    }
    return float(sum((v / SIGMA[k]) ** 2 for k, v in terms.items()))


class DescriptorMatcher:
    """Size/shape features from depth and mask, assigned one-to-one by the Hungarian algorithm."""

    name = "descriptor"

    def scores(self, detection: Detection, scene: Scene) -> np.ndarray:
        """Probability (masks × parts) that each mask shows each part."""
        names = part_names(scene)
        expected = [expected_shape(scene, n) for n in names]
        cost = np.array([[pair_cost(shape(m), e) for e in expected] for m in detection.masks])
        logits = -0.5 * cost
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)

    def match(self, detection: Detection, scene: Scene, constraints: Mapping[int, str]) -> MatchResult:
        """Hungarian assignment on :meth:`scores` with the reviewer's pairs fixed."""
        if not detection.masks:
            raise MatchError("no masks to match: the detector found no parts")
        p = self.scores(detection, scene)
        return assign(p, detection.numbers, part_names(scene), constraints, matcher=self.name)
