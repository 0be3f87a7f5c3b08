"""A reviewer's fixes of the detection: add a missed part at a pixel, merge masks, split a mask.

Each edit re-segments only around what it names and keeps every other mask's number, so the numbers the
reviewer saw stay valid: a merged mask keeps the lowest of its numbers, new masks (an added part, the
pieces of a split) take the next free numbers.

- **add** at (x, y): the part standing on the table there. Its pixels are found again with relaxed
  thresholds (no minimum size, a lower height) in a window around the point; when the point lies inside
  an existing mask, that mask swallowed the part, and it is split between its own centre and the point.
- **merge**: the union of the masks.
- **split**: the mask cut in two along its narrowest waist (watershed from its two farthest-apart
  distance-transform peaks), or in halves along its long axis when it has no waist.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import cv2
import numpy as np
from numpy.typing import NDArray

from matching.detect import DetectConfig, Detection, DetectionError, Mask, candidates
from matching.feedback import MatchFeedback
from schemas.match import DetectionEdit
from schemas.scene import Scene

ADD_WINDOW_PX = 90
"""Half-size of the window searched around an added point."""
ADD_SNAP_PX = 10
"""An added point this close to the part's pixels still finds it (a click on the rim)."""
MIN_PIECE_PX = 20


def apply_edits(
    detection: Detection, edits: Sequence[DetectionEdit], scene: Scene, config: DetectConfig | None = None
) -> tuple[Detection, dict[int, str]]:
    """The detection after ``edits`` (in order), and the names the edits gave their new masks."""
    cfg = config or DetectConfig()
    masks = {m.number: m.pixels for m in detection.masks}
    named: dict[int, str] = {}
    for edit in edits:
        if edit.kind == "add":
            assert edit.point is not None
            new = _add(detection, masks, edit.point, scene, cfg)
        elif edit.kind == "merge":
            new = _merge(masks, edit.masks)
        else:
            new = _split(masks, edit.masks[0], None)
        if edit.name is not None:
            for number in new[:1]:
                named = {m: n for m, n in named.items() if n != edit.name}
                named[number] = edit.name
    named = {m: n for m, n in named.items() if m in masks}
    return _rebuild(detection, masks), named


def apply_feedback(
    detection: Detection, feedback: MatchFeedback, scene: Scene, fixed: Mapping[int, str] | None = None
) -> tuple[Detection, dict[int, str]]:
    """One round of feedback: the detection after its edits, and the constraints the matcher must keep.

    The round's pairs and the names its edits gave join ``fixed`` (earlier constraints); where they name the
    same mask or part the newer word wins, and within the round an edit's name wins over a pair. Earlier
    constraints on masks an edit removed are dropped.
    """
    detection, named = apply_edits(detection, feedback.edits, scene)
    new = {m: n for m, n in feedback.pairs if n not in named.values()} | named
    kept = {m: n for m, n in (fixed or {}).items() if m in detection.numbers and m not in new and n not in new.values()}
    return detection, kept | new


def _check(masks: dict[int, NDArray[np.bool_]], numbers: Sequence[int]) -> None:
    unknown = [n for n in numbers if n not in masks]
    if unknown:
        raise DetectionError(f"no mask {unknown[0]} to edit; masks: {sorted(masks)}")


def _next(masks: dict[int, NDArray[np.bool_]]) -> int:
    return max(masks, default=0) + 1


def _merge(masks: dict[int, NDArray[np.bool_]], numbers: Sequence[int]) -> list[int]:
    _check(masks, numbers)
    keep = min(numbers)
    union = np.any([masks[n] for n in numbers], axis=0)
    for n in numbers:
        del masks[n]
    masks[keep] = union
    return [keep]


def _split(masks: dict[int, NDArray[np.bool_]], number: int, point: tuple[int, int] | None) -> list[int]:
    """Cut mask ``number`` in two; with ``point`` the second piece is the one around the point."""
    _check(masks, [number])
    blob = masks[number]
    a, b = _two_pieces(blob, point)
    if a.sum() < MIN_PIECE_PX or b.sum() < MIN_PIECE_PX:
        raise DetectionError(f"mask {number} is too small to split ({int(blob.sum())} pixels)")
    masks[number] = a
    new = _next(masks)
    masks[new] = b
    return [new, number] if point is not None else [number, new]


def _two_pieces(blob: NDArray[np.bool_], point: tuple[int, int] | None) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    dist = np.asarray(cv2.distanceTransform(blob.astype(np.uint8), cv2.DIST_L2, 5), np.float32)
    first = np.unravel_index(int(np.argmax(dist)), dist.shape)
    if point is not None:
        x, y = point
        second = (y, x)
        if np.hypot(first[0] - y, first[1] - x) < 3:  # the point is the blob's centre: seed away from it
            ys, xs = np.nonzero(blob)
            far = int(np.argmax((ys - y) ** 2 + (xs - x) ** 2))
            first = (ys[far], xs[far])
    else:
        local = (dist == cv2.dilate(dist, np.ones((9, 9), np.uint8))) & (dist >= 2)
        ys, xs = np.nonzero(local)
        if len(ys) < 2:
            return _halves(blob)
        far = int(np.argmax((ys - first[0]) ** 2 + (xs - first[1]) ** 2))
        second = (ys[far], xs[far])
        if np.hypot(second[0] - first[0], second[1] - first[1]) < 6:
            return _halves(blob)
    markers = np.zeros(blob.shape, np.int32)
    cv2.circle(markers, (int(first[1]), int(first[0])), 2, 1, -1)
    cv2.circle(markers, (int(second[1]), int(second[0])), 2, 2, -1)
    markers[~blob] = 0
    bg = cv2.dilate(blob.astype(np.uint8), np.ones((5, 5), np.uint8)) == 0
    markers[bg] = 3
    ws = cv2.watershed(np.dstack([(dist / max(float(dist.max()), 1e-6) * 255).astype(np.uint8)] * 3), markers)
    a, b = (ws == 1) & blob, (ws == 2) & blob
    boundary = blob & ~a & ~b  # watershed lines: give them to the nearer piece
    if boundary.any():
        da = cv2.distanceTransform((~a).astype(np.uint8), cv2.DIST_L2, 3)
        db = cv2.distanceTransform((~b).astype(np.uint8), cv2.DIST_L2, 3)
        a |= boundary & (da <= db)
        b |= boundary & (da > db)
    return a, b


def _halves(blob: NDArray[np.bool_]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Cut across the long axis through the centroid (a blob with no waist, e.g. two plates edge to edge)."""
    ys, xs = np.nonzero(blob)
    pts = np.stack([xs, ys], axis=1).astype(float)
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre, full_matrices=False)
    side = (pts - centre) @ vt[0] < 0
    a = np.zeros_like(blob)
    a[ys[side], xs[side]] = True
    return a, blob & ~a


def _add(
    detection: Detection, masks: dict[int, NDArray[np.bool_]], point: tuple[int, int], scene: Scene, cfg: DetectConfig
) -> list[int]:
    h, w = detection.depth.shape
    x, y = point
    if not (0 <= x < w and 0 <= y < h):
        raise DetectionError(f"point ({x}, {y}) lies outside the {w}×{h} image; x runs 0…{w - 1}, y 0…{h - 1}")
    for number, pixels in masks.items():
        if pixels[y, x]:
            return _split(masks, number, point)  # that mask swallowed the part
    relaxed = replace(cfg, min_height=0.5 * cfg.min_height)
    cand = candidates(detection.depth, detection.camera, scene, relaxed)
    window = np.zeros_like(cand)
    window[max(0, y - ADD_WINDOW_PX) : y + ADD_WINDOW_PX, max(0, x - ADD_WINDOW_PX) : x + ADD_WINDOW_PX] = True
    taken = np.any(list(masks.values()), axis=0) if masks else np.zeros_like(cand)
    cand &= window & ~taken
    _, labels = cv2.connectedComponents(cand.astype(np.uint8), connectivity=4)
    label = int(labels[y, x])
    if label == 0:
        ys, xs = np.nonzero(labels)
        near = (ys - y) ** 2 + (xs - x) ** 2
        if not len(ys) or near.min() > ADD_SNAP_PX**2:
            raise DetectionError(
                f"nothing stands on the table at ({x}, {y}): the depth shows no part within {ADD_SNAP_PX} px; "
                "point at the part itself, using the grid of the annotated image"
            )
        label = int(labels[ys[int(np.argmin(near))], xs[int(np.argmin(near))]])
    new = _next(masks)
    masks[new] = labels == label
    return [new]


def _rebuild(detection: Detection, masks: dict[int, NDArray[np.bool_]]) -> Detection:
    pts = detection.camera.backproject(detection.depth)
    gray = detection.rgb.astype(np.float64).mean(axis=2) / 255.0
    out = tuple(Mask(number=n, pixels=px, points=pts[px], gray=gray[px]) for n, px in sorted(masks.items()) if px.any())
    return Detection(rgb=detection.rgb, depth=detection.depth, camera=detection.camera, masks=out)
