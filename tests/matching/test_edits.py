"""Detection edits on real rendered views: a missed part added at a pixel, split masks merged, merged ones split;
untouched masks keep their numbers."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from matching.detect import Detection, DetectionError, Mask, detect
from matching.edits import apply_edits
from matching.layouts import Capture, TrialWorld, truth
from matching.refine import _inside
from schemas.match import DetectionEdit
from schemas.scene import Scene
from specs import load_scene


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def view(scene: Scene) -> Iterator[tuple[Capture, Detection]]:
    tw = TrialWorld(scene)
    try:
        cap = tw.capture(2)
        yield cap, detect(cap.rgb, cap.depth, cap.camera, scene)
    finally:
        tw.close()


def _number_of(det: Detection, cap: Capture, name: str) -> int:
    gt = truth(tuple((m.number, m.pixels) for m in det.masks), cap)
    return next(m for m, n in gt.items() if n == name)


def _without(det: Detection, numbers: set[int], extra: tuple[Mask, ...] = ()) -> Detection:
    masks = tuple(m for m in det.masks if m.number not in numbers) + extra
    return Detection(
        rgb=det.rgb, depth=det.depth, camera=det.camera, masks=tuple(sorted(masks, key=lambda m: m.number))
    )


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / (a | b).sum())


def test_a_missed_part_is_found_again_at_the_point(view: tuple[Capture, Detection], scene: Scene) -> None:
    cap, det = view
    lost = det.mask(_number_of(det, cap, "gear3"))
    missed = _without(det, {lost.number})
    x, y = _inside(cap.labels == cap.names.index("gear3"))  # a pixel inside the part, as a person would click
    fixed, named = apply_edits(missed, [DetectionEdit(kind="add", point=(x, y), name="gear3")], scene)
    new = max(fixed.numbers)
    assert named == {new: "gear3"}
    assert _iou(fixed.mask(new).pixels, lost.pixels) > 0.8
    for m in missed.masks:  # the others keep their numbers and pixels
        assert (fixed.mask(m.number).pixels == m.pixels).all()


def test_a_point_inside_a_merged_mask_splits_it(view: tuple[Capture, Detection], scene: Scene) -> None:
    cap, det = view
    a, b = det.mask(_number_of(det, cap, "gear1")), det.mask(_number_of(det, cap, "gear2"))
    both = Mask(number=a.number, pixels=a.pixels | b.pixels, points=np.zeros((0, 3)), gray=np.zeros(0))
    merged = _without(det, {a.number, b.number}, (both,))
    point = _inside(cap.labels == cap.names.index("gear2"))
    fixed, named = apply_edits(merged, [DetectionEdit(kind="add", point=point, name="gear2")], scene)
    (new,) = named
    assert named[new] == "gear2" and _iou(fixed.mask(new).pixels, b.pixels) > 0.9
    assert _iou(fixed.mask(a.number).pixels, a.pixels) > 0.9


def test_merge_and_split_undo_each_other(view: tuple[Capture, Detection], scene: Scene) -> None:
    cap, det = view
    plate = det.mask(_number_of(det, cap, "cover_plate"))
    cols = np.nonzero(plate.pixels.any(axis=0))[0]
    left = plate.pixels.copy()
    left[:, int(np.median(cols)) :] = False
    halves = (
        Mask(number=plate.number, pixels=left, points=np.zeros((0, 3)), gray=np.zeros(0)),
        Mask(number=9, pixels=plate.pixels & ~left, points=np.zeros((0, 3)), gray=np.zeros(0)),
    )
    split = _without(det, {plate.number}, halves)
    merged, named = apply_edits(
        split, [DetectionEdit(kind="merge", masks=(9, plate.number), name="cover_plate")], scene
    )
    assert named == {plate.number: "cover_plate"} and 9 not in merged.numbers
    assert (merged.mask(plate.number).pixels == plate.pixels).all()
    assert len(merged.mask(plate.number).points) == plate.area_px  # world points rebuilt for the new pixels

    g1, g2 = det.mask(_number_of(det, cap, "gear1")), det.mask(_number_of(det, cap, "gear2"))
    joined, _ = apply_edits(det, [DetectionEdit(kind="merge", masks=(g1.number, g2.number))], scene)
    back, _ = apply_edits(joined, [DetectionEdit(kind="split", masks=(min(g1.number, g2.number),))], scene)
    pieces = [back.mask(min(g1.number, g2.number)).pixels, back.mask(max(back.numbers)).pixels]
    best = max(
        _iou(pieces[0], g1.pixels) + _iou(pieces[1], g2.pixels), _iou(pieces[0], g2.pixels) + _iou(pieces[1], g1.pixels)
    )
    assert best > 1.8


def test_bad_edits_say_what_is_wrong(view: tuple[Capture, Detection], scene: Scene) -> None:
    _, det = view
    with pytest.raises(DetectionError, match="no mask 42 to edit; masks: \\[1, 2, 3, 4, 5\\]"):
        apply_edits(det, [DetectionEdit(kind="split", masks=(42,))], scene)
    with pytest.raises(DetectionError, match="outside the 640×480 image"):
        apply_edits(det, [DetectionEdit(kind="add", point=(900, 10))], scene)
    table = next(
        (x, y) for y in range(470, 300, -5) for x in range(5, 600, 5) if not any(m.pixels[y, x] for m in det.masks)
    )
    with pytest.raises(DetectionError, match="nothing stands on the table"):
        apply_edits(det, [DetectionEdit(kind="add", point=table)], scene)
    with pytest.raises(ValueError, match="two or more different masks"):
        DetectionEdit(kind="merge", masks=(3, 3))
