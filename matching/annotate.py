"""The annotated image a reviewer (or a VLM) sees: tinted, outlined, numbered masks, optionally a pixel grid.

The grid's labelled lines give the reviewer coordinates to point at ("gear3 @ 412,230" adds a missed
part there), in the image's own pixels: x to the right, y down, (0, 0) the top-left corner.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from matching.detect import Detection, DetectionError

PALETTE: tuple[tuple[int, int, int], ...] = (
    (230, 25, 75),
    (60, 180, 75),
    (255, 225, 25),
    (0, 130, 200),
    (245, 130, 48),
    (145, 30, 180),
    (70, 240, 240),
    (240, 50, 230),
    (210, 245, 60),
    (250, 190, 212),
)

GRID_STEP_PX = 40
"""Grid spacing; every second line is labelled with its coordinate."""


def annotate(detection: Detection, labels: dict[int, str] | None = None, *, grid: bool = False) -> NDArray[np.uint8]:
    """The colour image with each mask tinted, outlined and numbered (like Grounded SAM's output).

    ``labels``: a name per mask number, written after the number; ``grid``: draw the pixel grid.
    """
    img = detection.rgb.astype(np.float64).copy()
    for m in detection.masks:
        tint = np.asarray(PALETTE[(m.number - 1) % len(PALETTE)], float)
        img[m.pixels] = 0.55 * img[m.pixels] + 0.45 * tint
    out = np.ascontiguousarray(np.clip(img, 0, 255).astype(np.uint8))
    if grid:
        _grid(out)
    for m in detection.masks:
        colour = PALETTE[(m.number - 1) % len(PALETTE)]
        contours, _ = cv2.findContours(m.pixels.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(out, contours, -1, colour, 1)
        cx, cy = m.centroid
        text = str(m.number) if not labels or m.number not in labels else f"{m.number}:{labels[m.number]}"
        _label(out, text, (cx, cy), tuple(int(0.5 * c) for c in colour))
    return out


def _grid(out: NDArray[np.uint8]) -> None:
    """Thin light lines every :data:`GRID_STEP_PX`, coordinates along the top and left edges."""
    h, w = out.shape[:2]
    layer = out.copy()
    for x in range(GRID_STEP_PX, w, GRID_STEP_PX):
        cv2.line(layer, (x, 0), (x, h - 1), (255, 255, 255), 1)
    for y in range(GRID_STEP_PX, h, GRID_STEP_PX):
        cv2.line(layer, (0, y), (w - 1, y), (255, 255, 255), 1)
    out[:] = (0.75 * out + 0.25 * layer).astype(np.uint8)  # faint: the masks stay readable
    font = cv2.FONT_HERSHEY_PLAIN
    for x in range(2 * GRID_STEP_PX, w, 2 * GRID_STEP_PX):
        cv2.putText(out, str(x), (x + 2, 11), font, 0.8, (255, 255, 255), 1, cv2.LINE_AA)
    for y in range(2 * GRID_STEP_PX, h, 2 * GRID_STEP_PX):
        cv2.putText(out, str(y), (2, y - 3), font, 0.8, (255, 255, 255), 1, cv2.LINE_AA)


def _label(out: NDArray[np.uint8], text: str, at: tuple[float, float], background: tuple[int, ...]) -> None:
    font, scale = cv2.FONT_HERSHEY_SIMPLEX, 0.5
    (tw, th), base = cv2.getTextSize(text, font, scale, 1)
    x0 = int(min(max(at[0] - tw / 2, 0), out.shape[1] - tw - 4))
    y0 = int(min(max(at[1] - th / 2 - 3, 0), out.shape[0] - th - base - 4))
    cv2.rectangle(out, (x0, y0), (x0 + tw + 4, y0 + th + base + 4), background, -1)
    cv2.putText(out, text, (x0 + 2, y0 + th + 2), font, scale, (255, 255, 255), 1, cv2.LINE_AA)


def png_bytes(image: NDArray[np.uint8]) -> bytes:
    """PNG encoding of an RGB image."""
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(image[:, :, ::-1]))
    if not ok:
        raise DetectionError("PNG encoding failed")
    return bytes(buf.tobytes())
