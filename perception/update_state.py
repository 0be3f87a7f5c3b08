"""UpdateState: keep ω^t consistent with what perception sees — the paper's three rules.

1. :func:`position_invariance` — an object not involved in the current action whose observed
   position moved more than ``move_threshold`` since it was last anchored loses ``pose_is_known``
   and every relation that depends on its position; objects that did not move keep their facts.
2. :func:`relation_validity` — ``is_inserted_to``, ``is_engaged_with`` and ``is_placed_on`` are
   re-checked from the estimated poses against the scene geometry (concentric with and low on a
   shaft; stacked on or meshing with a gear; resting on the target's support); a relation that
   perception contradicts is removed, one newly observed (allowed by the scene's constraints, for
   a part nobody holds or moves) is added. Removing uses looser tolerances than adding.
3. :func:`pose_consistency` — a part of the current action that is lost (no mask / no pose for
   longer than ``lost_grace_s``) or whose pose jumped inconsistently loses ``pose_is_known``, so
   the BT's action unit re-estimates it (``retrieve_pose``).

Only *trusted* estimates act (completeness within [min, max]: not half hidden, not merged with a
neighbour). The rules read perception (M1, M2), ω, the scene spec (CAD sizes, the fixed fixtures'
poses and the constraints) and :class:`RuleMemory` — never the simulator's ground truth.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from perception.pose import PoseEstimate, PoseEstimates
from perception.tracker import MaskObservation
from schemas.bt import Action
from schemas.features import GearMeshFeature, PegFeature
from schemas.scene import Scene, SceneObject
from schemas.shapes import footprint_period, wrap_period
from schemas.world import Fact, WorldState
from sim.parts import height, support_top
from sim.poses import planar_point

RELATIONS = ("is_inserted_to", "is_engaged_with", "is_placed_on")
"""Relations that depend on positions (``hold`` does not: the grasp is the robot's own state)."""

RELATION_OF = {"can_insert_to": "is_inserted_to", "can_engage_with": "is_engaged_with", "can_place_on": "is_placed_on"}
"""The relation each static constraint allows."""


@dataclass(frozen=True)
class UpdateRules:
    """Thresholds of the three rules (metres, radians, seconds)."""

    move_threshold: float = 0.02
    """Rule 1: displacement since the anchor that counts as moved."""
    min_completeness: float = 0.85
    """A trusted estimate without a model fit sees at least this fraction of the CAD top face …"""
    max_completeness: float = 1.6
    """… and at most this much (more: the mask is merged with a neighbour)."""
    min_arc: float = 0.45
    """A gear is trusted when its circle fit saw at least this fraction of its rim …"""
    min_completeness_rim: float = 0.2
    """… and this much of its top face."""
    min_completeness_outline: float = 0.4
    """A plate is trusted when its visible sides fix the outline fit and this much of its top face is seen
    (less: the mask is likely another object's); without an outline fit it needs ``min_completeness``."""
    insert_xy_tol: float = 0.004
    """Rule 2, adding ``is_inserted_to``: axis offset from the shaft."""
    insert_keep_xy_tol: float = 0.009
    """Rule 2, keeping ``is_inserted_to``: a larger offset contradicts it."""
    insert_min_overlap: float = 0.01
    """The bore overlaps the shaft by at least this much (bottom this far below the shaft top)."""
    stack_xy_tol: float = 0.006
    """``is_engaged_with`` by stacking: axis offset from the target gear."""
    mesh_tol: float = 0.006
    """``is_engaged_with`` by meshing: error of the centre distance against the pitch radii sum."""
    z_tol: float = 0.008
    """Resting heights (stacked, placed) within this of the support."""
    place_xy_tol: float = 0.012
    """``is_placed_on``: centre offset from the target (keeping: twice this)."""
    place_yaw_tol: float = 0.12
    """``is_placed_on`` a plate on a plate: yaw difference modulo π."""
    lost_grace_s: float = 0.5
    """Rule 3: an action's part unseen this long is lost."""
    jump_threshold: float = 0.015
    """Rule 3: horizontal jump of a resting action part from its anchor."""
    held_max_speed: float = 1.0
    """Rule 3: fastest plausible motion of a part the robot moves (m/s)."""
    add_relations: bool = True
    """Rule 2 may add newly observed relations."""
    confirm_frames: int = 2
    """Rules 1 and 2 act on evidence seen in this many frames in a row (one bad frame changes nothing)."""


@dataclass(frozen=True)
class RuleMemory:
    """What the rules remember between frames: anchors (where each object's facts were confirmed)
    and the last trusted estimate of each object."""

    anchors: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    previous: Mapping[str, PoseEstimate] = field(default_factory=dict)
    strikes: Mapping[str, int] = field(default_factory=dict)
    """Evidence of rules 1 and 2 (``moved:gear1``, ``contradicted:is_inserted_to(gear1, shaft1)`` …) →
    how many frames in a row, before this one, showed it."""


def action_parts(action: Action | None, scene: Scene) -> frozenset[str]:
    """The movable parts among the current action's arguments."""
    if action is None:
        return frozenset()
    ids = set(scene.ids("part"))
    return frozenset(a for a in action.args if a in ids)


def held_parts(state: WorldState) -> frozenset[str]:
    """Parts some tool holds in ω (``hold(tool, part)``)."""
    return frozenset(f.args[1] for f in state.with_predicate("hold") if len(f.args) == 2)


def trusted(est: PoseEstimate | None, rules: UpdateRules) -> bool:
    """True for an estimate to act on: enough of the top face seen (or, for a gear, enough of its
    rim for the circle fit), and not so much that the mask must be fused with a neighbour's."""
    if est is None or est.completeness > rules.max_completeness:
        return False
    if est.round:  # a round part seen well always shows enough rim for the circle fit
        return est.fit == "circle" and est.arc >= rules.min_arc and est.completeness >= rules.min_completeness_rim
    if est.fit == "rect":  # a plate whose visible sides fix its outline
        return est.completeness >= rules.min_completeness_outline
    return est.completeness >= rules.min_completeness


def _moved(est: PoseEstimate, anchor: tuple[float, float, float] | None, threshold: float) -> bool:
    return anchor is not None and float(np.linalg.norm(est.position - np.asarray(anchor))) > threshold


def position_facts(state: WorldState, name: str) -> tuple[Fact, ...]:
    """``pose_is_known(name)`` and every position relation ``name`` takes part in."""
    out = [f for f in state.facts if f.predicate in RELATIONS and name in f.args]
    pk = Fact(predicate="pose_is_known", args=(name,))
    return (pk, *out) if state.holds(pk) else tuple(out)


def _confirmed(memory: RuleMemory, key: str, rules: UpdateRules) -> bool:
    """True when the evidence ``key``, seen in this frame, was also seen in the frames before it."""
    return memory.strikes.get(key, 0) + 1 >= rules.confirm_frames


def moved_objects(
    estimates: PoseEstimates,
    memory: RuleMemory,
    rules: UpdateRules,
    involved: Collection[str],
    vacated: Collection[str] = (),
) -> dict[str, str]:
    """Rule 1's evidence in this frame: evidence key → object not involved that is away from its anchor,
    or not seen well anywhere while the camera looks through the place it was (``vacated``,
    :mod:`perception.vacancy`)."""
    out = {}
    for name, est in estimates.items():
        if name in involved or est is None or not trusted(est, rules):
            continue
        if _moved(est, memory.anchors.get(name), rules.move_threshold):
            out[f"moved:{name}"] = name
    for name in vacated:
        if name not in involved and not trusted(estimates.get(name), rules):
            out[f"moved:{name}"] = name
    return out


def position_invariance(
    state: WorldState,
    estimates: PoseEstimates,
    memory: RuleMemory,
    rules: UpdateRules,
    *,
    involved: Collection[str] = (),
    vacated: Collection[str] = (),
) -> WorldState:
    """Rule 1: objects not involved in the action that moved lose their position facts."""
    drop: list[Fact] = []
    for key, name in moved_objects(estimates, memory, rules, involved, vacated).items():
        if _confirmed(memory, key, rules):
            drop.extend(position_facts(state, name))
    return state.apply(delete=drop) if drop else state


def relation_evidence(
    state: WorldState,
    estimates: PoseEstimates,
    memory: RuleMemory,
    scene: Scene,
    rules: UpdateRules,
    involved: Collection[str],
) -> tuple[dict[str, Fact], dict[str, Fact]]:
    """Rule 2's evidence in this frame: (relations of ω contradicted, relations newly observed), by key."""

    def pose_of(name: str) -> PoseEstimate | None:
        est = estimates.get(name)
        return est if trusted(est, rules) else memory.previous.get(name)

    contradicted = {}
    for fact in state.facts:
        if fact.predicate not in RELATIONS or len(fact.args) != 2:
            continue
        part, target = fact.args
        est = estimates.get(part)
        if est is None or not trusted(est, rules) or part in involved:
            continue
        verdict = relation_holds(
            fact.predicate, scene.object(part), est, scene.object(target), pose_of(target), rules, keep=True
        )
        if verdict is False:
            contradicted[f"contradicted:{fact}"] = fact
    observed = {}
    if rules.add_relations:
        busy = set(involved) | held_parts(state)
        for c in scene.constraints:
            rel = RELATION_OF.get(c.predicate)
            if rel is None or len(c.args) != 2:
                continue
            part, target = c.args
            fact = Fact(predicate=rel, args=(part, target))
            est = estimates.get(part)
            if part in busy or state.holds(fact) or est is None or not trusted(est, rules):
                continue
            if relation_holds(rel, scene.object(part), est, scene.object(target), pose_of(target), rules, keep=False):
                observed[f"observed:{fact}"] = fact
    return contradicted, observed


def relation_validity(
    state: WorldState,
    estimates: PoseEstimates,
    memory: RuleMemory,
    scene: Scene,
    rules: UpdateRules,
    *,
    involved: Collection[str] = (),
) -> WorldState:
    """Rule 2: remove relations perception contradicts; add relations it newly observes."""
    contradicted, observed = relation_evidence(state, estimates, memory, scene, rules, involved)
    drop = [f for k, f in contradicted.items() if _confirmed(memory, k, rules)]
    add = [f for k, f in observed.items() if _confirmed(memory, k, rules)]
    return state.apply(add=add, delete=drop) if (add or drop) else state


def pose_consistency(
    state: WorldState,
    m1: MaskObservation,
    estimates: PoseEstimates,
    memory: RuleMemory,
    rules: UpdateRules,
    *,
    involved: Collection[str] = (),
    moving: Collection[str] = (),
) -> WorldState:
    """Rule 3: an action's part that is lost or jumped loses ``pose_is_known``.

    ``moving``: parts the robot itself moves now (held, or grasped by a running skill) — they are
    not declared lost (the fingers hide them) and may move as fast as ``held_max_speed``.
    """
    drop = []
    carried = set(moving) | held_parts(state)
    for name in involved:
        pk = Fact(predicate="pose_is_known", args=(name,))
        if not state.holds(pk):
            continue
        est = estimates.get(name)
        track = m1.tracks.get(name)
        unseen = track is None or (track.lost and m1.t - track.last_seen > rules.lost_grace_s)
        if name in carried:
            prev = memory.previous.get(name)
            if trusted(est, rules) and prev is not None and est is not None:
                dt = max(est.t - prev.t, 1e-3)
                if (
                    float(np.linalg.norm(est.position - prev.position))
                    > rules.held_max_speed * dt + rules.jump_threshold
                ):
                    drop.append(pk)
            continue
        if unseen or (est is None and track is not None and m1.t - track.last_seen > rules.lost_grace_s):
            drop.append(pk)
            continue
        anchor = memory.anchors.get(name)
        jumped = est is not None and anchor is not None and math.dist(est.pose.position[:2], anchor[:2])
        if trusted(est, rules) and jumped and jumped > rules.jump_threshold:
            drop.append(pk)
    return state.apply(delete=drop) if drop else state


def update_state(
    state: WorldState,
    current_action: Action | None,
    m1: MaskObservation,
    m2: PoseEstimates,
    *,
    scene: Scene,
    memory: RuleMemory,
    rules: UpdateRules | None = None,
    moving: Collection[str] = (),
    vacated: Collection[str] = (),
) -> WorldState:
    """ω^t from ω^{t−1}: rule 1, then rule 2, then rule 3 (each a pure function of its inputs).
    ``vacated``: objects whose last seen place the camera now looks through (rule 1's negative evidence)."""
    rules = rules or UpdateRules()
    involved = action_parts(current_action, scene)
    carried = involved | set(moving) | held_parts(state)
    state = position_invariance(state, m2, memory, rules, involved=carried, vacated=vacated)
    state = relation_validity(state, m2, memory, scene, rules, involved=carried)
    return pose_consistency(state, m1, m2, memory, rules, involved=involved, moving=moving)


def update_memory(
    memory: RuleMemory,
    before: WorldState,
    after: WorldState,
    current_action: Action | None,
    m2: PoseEstimates,
    scene: Scene,
    rules: UpdateRules,
    *,
    moving: Collection[str] = (),
    vacated: Collection[str] = (),
) -> RuleMemory:
    """Memory after a frame: the strikes of rules 1 and 2 (frames in a row with the same evidence,
    judged on ω ``before`` the update); anchors follow the parts the robot moves, start at an
    object's first trusted sighting and move on once a move is confirmed; ``previous`` keeps each
    object's last trusted estimate."""
    involved = action_parts(current_action, scene) | set(moving) | held_parts(before)
    moved = moved_objects(m2, memory, rules, involved, vacated)
    contradicted, observed = relation_evidence(before, m2, memory, scene, rules, involved)
    strikes = {k: memory.strikes.get(k, 0) + 1 for k in (*moved, *contradicted, *observed)}
    confirmed_moves = {name for k, name in moved.items() if _confirmed(memory, k, rules)}
    anchors = dict(memory.anchors)
    previous = dict(memory.previous)
    carried = set(moving) | held_parts(after)
    for name in carried:
        if not trusted(m2.get(name), rules):
            anchors.pop(name, None)  # moved out of sight: re-anchor at the next good sighting
    for name, est in m2.items():
        if est is None or not trusted(est, rules):
            continue
        previous[name] = est
        if name in carried or name in confirmed_moves or name not in anchors:
            anchors[name] = est.pose.position
    return replace(memory, anchors=anchors, previous=previous, strikes=strikes)


def confirm(memory: RuleMemory, est: PoseEstimate) -> RuleMemory:
    """Memory after ``retrieve_pose`` confirmed an estimate: the object is anchored there."""
    return replace(
        memory, anchors={**memory.anchors, est.name: est.pose.position}, previous={**memory.previous, est.name: est}
    )


def relation_holds(
    predicate: str,
    part_obj: SceneObject,
    part: PoseEstimate,
    target: SceneObject,
    target_pose: PoseEstimate | None,
    rules: UpdateRules,
    *,
    keep: bool,
) -> bool | None:
    """Does the geometry support ``predicate(part, target)``? ``None`` when it cannot be judged.

    ``keep=True`` uses the looser tolerances for an existing relation (hysteresis).
    """
    p = part.position
    if target.kind == "fixed":
        t_pos = np.asarray(target.pose.position, float)
        t_yaw = target.pose.yaw
    elif target_pose is not None:
        t_pos, t_yaw = target_pose.position, target_pose.pose.yaw
    else:
        return None
    offset = float(np.linalg.norm(p[:2] - t_pos[:2]))
    if predicate == "is_inserted_to":
        fit = part_obj.best_fit(target)
        if fit is None:
            return None
        tol = rules.insert_keep_xy_tol if keep else rules.insert_xy_tol
        overlap = rules.insert_min_overlap * (0.5 if keep else 1.0)
        own, other = fit  # (hole, peg) or (pin, hole): the part's feature, the target's
        axis_offset = float(
            np.linalg.norm(planar_point(p, part.pose.yaw, own.position) - planar_point(t_pos, t_yaw, other.position))
        )
        if isinstance(other, PegFeature):  # the part's hole over the target's peg: low enough on it
            return bool(
                axis_offset <= tol and p[2] + own.position[2] <= t_pos[2] + other.position[2] + other.height - overlap
            )
        # the part's pin in the target's hole: deeper than the overlap
        return bool(
            axis_offset <= tol and p[2] + own.position[2] <= t_pos[2] + other.position[2] + other.depth - overlap
        )
    if predicate == "is_placed_on":
        top = t_pos[2] + support_top(target)
        tol = rules.place_xy_tol * (2.0 if keep else 1.0)
        level = bool(abs(p[2] - top) <= rules.z_tol * (2.0 if keep else 1.0))
        yaw_ok = True
        period = footprint_period(part_obj.solid)  # what the camera tells of the part's yaw (0: nothing)
        if target.kind == "fixed" and period > 0 and footprint_period(target.solid) > 0:
            yaw_ok = abs(wrap_period(part.pose.yaw - t_yaw, period)) <= rules.place_yaw_tol * (2.0 if keep else 1.0)
        return bool(offset <= tol and level and yaw_ok)
    if predicate == "is_engaged_with":
        meshes = _meshes(target)
        if not meshes:
            return None
        scale = 1.5 if keep else 1.0
        top = t_pos[2] + height(target)
        stacked = offset <= rules.stack_xy_tol * scale and abs(p[2] - top) <= rules.z_tol * scale
        return bool(stacked) or _meshing(offset, part_obj, p, t_pos, rules.mesh_tol * scale, meshes)
    return None


def _meshes(obj: SceneObject) -> list[GearMeshFeature]:
    """The object's toothed layers (declared, or a gear's own), from the bottom up."""
    return sorted((f for f in obj.all_features() if isinstance(f, GearMeshFeature)), key=lambda f: f.z)


def _meshing(
    offset: float, part: SceneObject, p: np.ndarray, t_pos: np.ndarray, tol: float, layers: list[GearMeshFeature]
) -> bool:
    """True when the part's bottom pitch circle touches one of the target's toothed ``layers`` at the observed
    centre distance and height."""
    own = _meshes(part)
    if not own:
        return False
    radius = own[0].radius
    for layer in layers:
        z = t_pos[2] + layer.z
        if abs(offset - (layer.radius + radius)) <= tol and z - 0.01 <= float(p[2]) <= z + layer.thickness:
            return True
    return False
