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
from schemas.scene import Scene
from schemas.shapes import tiers

SIGMA = {"log_area": 0.15, "log_major": 0.1, "log_minor": 0.1, "height": 0.003, "high_fraction": 0.12}
"""Tolerances of each feature (log ratios for sizes, metres for height)."""


def expected_shape(scene: Scene, name: str) -> Shape:
    """What :func:`.features.shape` should measure for an unoccluded part, from its spec geometry: the
    footprint's area and extents, the height, and the share of the top-view area on faces above
    :data:`.features.HIGH_LAYER` (a compound gear's upper gear, a tall block) — for any shape of the scene."""
    layers = tiers(scene.object(name).solid)
    hx = max(t.half[0] for t in layers)
    hy = max(t.half[1] for t in layers)
    total = sum(t.area for t in layers)
    high = sum(t.area for t in layers if t.top > HIGH_LAYER) / total
    return Shape(layers[0].area, 2 * max(hx, hy), 2 * min(hx, hy), layers[-1].top, high)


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
