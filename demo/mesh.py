"""Tooth phase for the demonstration: turn a gear being inserted so its teeth fall into its neighbour's gaps.

Gears on neighbouring shafts whose pitch circles touch (gear1 on shaft1 and the double gear on shaft2)
mesh; without this the rendered teeth of the two would cut into each other. Pure geometry: the gear
outline of :mod:`sim.shapes` has tooth k centred at angle (k + ½)·2π/n and gap k at k·2π/n.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from demo.motion import Placement, quat_yaw
from schemas.scene import GearGeometry, Scene

PITCH_TOLERANCE = 0.002
"""Centre distances within this of the sum of pitch radii count as meshing (m)."""


def gear_layers(geo: GearGeometry) -> tuple[tuple[float, float, float, int], ...]:
    """(z0, z1, pitch radius, teeth) of each layer of a gear, in the part frame."""
    out = []
    z = 0.0
    for radius, thickness, teeth in ((geo.radius, geo.thickness, geo.teeth), *geo.layers):
        out.append((z, z + thickness, radius, teeth))
        z += thickness
    return tuple(out)


def meshing_yaw(
    scene: Scene, part: str, pos: tuple[float, float, float], yaw: float, seated: Mapping[str, Placement]
) -> float:
    """The yaw nearest to ``yaw`` at which ``part`` at ``pos`` meshes with the first seated gear it touches.

    Returns ``yaw`` unchanged when the part is no gear or no seated gear's pitch circle touches its own.
    """
    geo = scene.object(part).geometry
    if not isinstance(geo, GearGeometry):
        return yaw
    for other, placed in seated.items():
        ogeo = scene.object(other).geometry
        if other == part or not isinstance(ogeo, GearGeometry):
            continue
        dx, dy = pos[0] - placed.pos[0], pos[1] - placed.pos[1]
        dist = math.hypot(dx, dy)
        for z0, z1, r_b, n_b in gear_layers(geo):
            for oz0, oz1, r_a, n_a in gear_layers(ogeo):
                overlap = min(z1 + pos[2], oz1 + placed.pos[2]) - max(z0 + pos[2], oz0 + placed.pos[2])
                if overlap > 0.001 and abs(dist - (r_a + r_b)) < PITCH_TOLERANCE:
                    return _interleave(quat_yaw(placed.quat), r_a, n_a, r_b, n_b, math.atan2(dy, dx), yaw)
    return yaw


def _interleave(yaw_a: float, r_a: float, n_a: int, r_b: float, n_b: int, theta: float, yaw_b: float) -> float:
    """Yaw of gear B (nearest ``yaw_b``) that puts a gap of B where A has a tooth, at the contact along ``theta``.

    ``theta`` points from A's centre to B's. Arc offsets along the common tangent match: a tooth of A at
    angle θ + α (arc α·r_a) needs a gap of B at angle θ + π − α·r_a/r_b.
    """
    p_a, p_b = 2 * math.pi / n_a, 2 * math.pi / n_b
    alpha = (yaw_a + 0.5 * p_a - theta + 0.5 * p_a) % p_a - 0.5 * p_a  # nearest tooth of A to the contact
    base = theta + math.pi - alpha * r_a / r_b  # a gap of B (k = 0) there
    return base + round((yaw_b - base) / p_b) * p_b
