"""The rectangle fit of a plate's outline: synthetic outlines with known answers."""

from __future__ import annotations

import math

import numpy as np

from perception.plate_fit import fit_rectangle

HALF = (0.05, 0.13)


def _outline(center: tuple[float, float], yaw: float, step: float = 0.002) -> np.ndarray:
    hx, hy = HALF
    xs = np.arange(-hx, hx, step)
    ys = np.arange(-hy, hy, step)
    local = np.concatenate(
        [
            np.stack([np.full_like(ys, hx), ys], 1),
            np.stack([np.full_like(ys, -hx), ys], 1),
            np.stack([xs, np.full_like(xs, hy)], 1),
            np.stack([xs, np.full_like(xs, -hy)], 1),
        ]
    )
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    return local @ rot.T + np.asarray(center)


def _angle_error(a: float, b: float) -> float:
    return abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


def test_a_half_hidden_outline_gives_the_true_centre_and_yaw() -> None:
    rng = np.random.default_rng(0)
    truth, yaw = (0.30, -0.20), 0.4
    pts = _outline(truth, yaw) + rng.normal(0, 0.001, (1, 2))
    # the arm hides everything on one side of a line through the middle: only one short side is left
    local_y = -math.sin(yaw) * (pts[:, 0] - truth[0]) + math.cos(yaw) * (pts[:, 1] - truth[1])
    seen = pts[local_y > 0.02]
    centroid = seen.mean(axis=0)
    fit = fit_rectangle(seen, HALF, centroid, yaw + 0.1)
    assert fit is not None and fit.determined
    assert fit.short_sides == 1 and fit.long_sides == 2
    assert np.linalg.norm(fit.center - truth) < 0.002  # the outline is not fooled …
    assert np.linalg.norm(centroid - truth) > 0.05  # … the centroid of what is left is
    assert _angle_error(fit.yaw, yaw) < 0.02
    assert 0.3 < fit.coverage < 0.8


def test_a_quarter_turn_start_is_resolved_by_the_top_surface() -> None:
    truth, yaw = (0.5, 0.0), 0.0
    pts = _outline(truth, yaw)
    hx, hy = HALF
    gx, gy = np.meshgrid(np.linspace(-hx, hx, 10), np.linspace(-hy, hy, 20))
    top = np.stack([gx.ravel(), gy.ravel()], 1) + np.asarray(truth)
    fit = fit_rectangle(pts, HALF, np.asarray(truth) + 0.01, yaw + math.pi / 2, top)
    assert fit is not None
    assert _angle_error(fit.yaw, yaw) < 0.01
    assert np.linalg.norm(fit.center - truth) < 0.001
    assert fit.long_sides == 2 and fit.short_sides == 2 and fit.coverage > 0.9


def test_one_long_side_alone_does_not_determine_the_plate() -> None:
    truth = (0.4, 0.1)
    pts = _outline(truth, 0.0)
    side = pts[np.abs(pts[:, 0] - (truth[0] + HALF[0])) < 1e-9]
    side = side[np.abs(side[:, 1] - truth[1]) < 0.08]  # the middle of one long side: it could slide along
    fit = fit_rectangle(side, HALF, side.mean(axis=0) - np.array([HALF[0], 0.0]), 0.0)
    assert fit is not None and not fit.determined


def test_too_few_points_give_no_fit() -> None:
    assert fit_rectangle(np.zeros((5, 2)), HALF, np.zeros(2), 0.0) is None
