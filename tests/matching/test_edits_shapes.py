"""apply_edits on small synthetic detections: a split of a blob with no waist, and where an added point may lie.

Written for the mutants of ``matching/edits.py`` that the rendered views of test_edits.py never reach: a mask
with no waist is cut in halves across its long axis (``_halves``), and a point is inside the image exactly when
``0 <= x < width`` and ``0 <= y < height``.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from matching.detect import Camera, Detection, DetectionError, Mask
from matching.edits import apply_edits
from schemas.match import DetectionEdit
from schemas.scene import Scene
from specs import load_scene

H, W = 40, 80


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


def _ellipse(ax: float, ay: float) -> NDArray[np.bool_]:
    yy, xx = np.mgrid[0:H, 0:W]
    # centred between pixels, so the blob is its own mirror image across either axis
    return np.asarray(((xx - (W - 1) / 2) / ax) ** 2 + ((yy - (H - 1) / 2) / ay) ** 2 <= 1)


def _detection(*blobs: NDArray[np.bool_]) -> Detection:
    """The blobs as masks 1, 2, … on a flat table 1 m below the camera."""
    camera = Camera(
        width=W, height=H, fx=50.0, fy=50.0, cx=W / 2, cy=H / 2, position=(0.0, 0.0, 1.0),
        rotation=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    )  # fmt: skip
    masks = tuple(
        Mask(number=i, pixels=b, points=np.zeros((int(b.sum()), 3)), gray=np.zeros(int(b.sum())))
        for i, b in enumerate(blobs, start=1)
    )
    return Detection(rgb=np.zeros((H, W, 3), np.uint8), depth=np.ones((H, W), np.float32), camera=camera, masks=masks)


@pytest.mark.parametrize(("ax", "ay", "axis"), [(14, 11, 1), (11, 14, 0)], ids=["wide", "tall"])
def test_a_blob_without_a_waist_is_cut_in_halves_across_its_long_axis(
    ax: float, ay: float, axis: int, scene: Scene
) -> None:
    blob = _ellipse(ax, ay)
    other = np.zeros_like(blob)
    other[0:3, 0:3] = True  # a second mask, untouched by the split
    edited, named = apply_edits(_detection(blob, other), [DetectionEdit(kind="split", masks=(1,))], scene)
    assert named == {}
    assert edited.numbers == (1, 2, 3)  # the piece that is not mask 1 takes the next free number
    pieces = {m.number: m.pixels for m in edited.masks}
    assert np.array_equal(pieces[2], other)
    first, second = pieces[1], pieces[3]
    assert not (first & second).any() and np.array_equal(first | second, blob)
    assert np.array_equal(first, np.flip(second, axis))  # halves: each the other's mirror image
    # the cut runs across the long axis: the pieces lie on either side of it, not side by side along it
    lo, hi = sorted((first, second), key=lambda p: float(np.nonzero(p)[axis].mean()))
    assert np.nonzero(lo)[axis].max() < np.nonzero(hi)[axis].min()
    centre = np.nonzero(blob)[axis].mean()
    assert np.nonzero(lo)[axis].max() <= centre <= np.nonzero(hi)[axis].min()


@pytest.mark.parametrize("point", [(-1, 5), (W, 5), (5, -1), (5, H), (W + 3, H + 3)])
def test_a_point_outside_the_image_is_refused(point: tuple[int, int], scene: Scene) -> None:
    with pytest.raises(DetectionError, match=f"outside the {W}×{H} image; x runs 0…{W - 1}, y 0…{H - 1}"):
        apply_edits(_detection(_ellipse(14, 11)), [DetectionEdit(kind="add", point=point)], scene)


@pytest.mark.parametrize("point", [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)])
def test_a_point_on_the_image_border_is_inside_it(point: tuple[int, int], scene: Scene) -> None:
    # nothing stands on the flat table there: the point is looked at, and refused for that reason only
    with pytest.raises(DetectionError, match=f"nothing stands on the table at \\({point[0]}, {point[1]}\\)"):
        apply_edits(_detection(_ellipse(14, 11)), [DetectionEdit(kind="add", point=point)], scene)


def _dumbbell() -> tuple[NDArray[np.bool_], tuple[int, int], tuple[int, int]]:
    """A big disc and a small one joined by a thin neck, and their centres as (x, y)."""
    yy, xx = np.mgrid[0:H, 0:W]
    big = (xx - 24) ** 2 + (yy - 20) ** 2 <= 11**2
    small = (xx - 50) ** 2 + (yy - 20) ** 2 <= 7**2
    neck = (abs(yy - 20) <= 1) & (xx >= 24) & (xx <= 50)
    return np.asarray(big | small | neck), (24, 20), (50, 20)


@pytest.mark.parametrize("at", ["big", "small"])
def test_a_point_inside_a_mask_splits_it_and_the_new_mask_is_the_piece_at_the_point(at: str, scene: Scene) -> None:
    blob, big_centre, small_centre = _dumbbell()
    point = big_centre if at == "big" else small_centre  # the big centre is the blob's distance-transform peak
    edited, named = apply_edits(_detection(blob), [DetectionEdit(kind="add", point=point, name="gear1")], scene)
    pieces = {m.number: m.pixels for m in edited.masks}
    assert sorted(pieces) == [1, 2] and named == {2: "gear1"}  # the new mask is the one the edit names
    old, new = pieces[1], pieces[2]
    assert not (old & new).any() and np.array_equal(old | new, blob)
    x, y = point
    assert new[y, x] and not old[y, x]
    if at == "big":  # a point at the peak: the other piece grows from the blob's end farthest from it
        ys, xs = np.nonzero(blob)
        far = int(np.argmax((ys - y) ** 2 + (xs - x) ** 2))
        assert old[ys[far], xs[far]] and old[small_centre[1], small_centre[0]]
    else:  # elsewhere: the other piece grows from the peak
        assert old[big_centre[1], big_centre[0]]


def test_a_split_seeds_its_pieces_at_the_two_farthest_apart_peaks(scene: Scene) -> None:
    blob, big_centre, small_centre = _dumbbell()
    edited, _ = apply_edits(_detection(blob), [DetectionEdit(kind="split", masks=(1,))], scene)
    pieces = {m.number: m.pixels for m in edited.masks}
    assert sorted(pieces) == [1, 2]
    assert not (pieces[1] & pieces[2]).any() and np.array_equal(pieces[1] | pieces[2], blob)
    assert pieces[1][big_centre[1], big_centre[0]]  # the highest peak keeps the mask's number
    assert pieces[2][small_centre[1], small_centre[0]]  # the peak farthest from it seeds the new mask


def test_a_named_split_gives_the_name_to_the_mask_that_keeps_its_number(scene: Scene) -> None:
    blob, big_centre, _ = _dumbbell()
    edited, named = apply_edits(_detection(blob), [DetectionEdit(kind="split", masks=(1,), name="gear2")], scene)
    assert edited.numbers == (1, 2) and named == {1: "gear2"}
    assert {m.number: m.pixels for m in edited.masks}[1][big_centre[1], big_centre[0]]


def test_a_mask_too_small_for_two_pieces_is_not_split(scene: Scene) -> None:
    tiny = np.zeros((H, W), bool)
    tiny[10:16, 10:16] = True  # 36 pixels: each half would be under MIN_PIECE_PX
    with pytest.raises(DetectionError, match=r"^mask 1 is too small to split \(36 pixels\)$"):
        apply_edits(_detection(tiny), [DetectionEdit(kind="split", masks=(1,))], scene)
