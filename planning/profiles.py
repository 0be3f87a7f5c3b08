"""What the offline planner knows about each scene object, from its aliases and its geometry alone.

An object's *profile* is what the vocabulary reads from its aliases in every language (``left shaft``
→ kind shaft, pos:l; ``gear one`` → idx:1; ``lid`` → mod:cover) plus what its geometry and looks say:
its place in a row of pegs standing side by side, its size and length among the parts of its kind,
its colour. Nothing here knows a kind of thing by name: kinds and modifiers are the scene's words.
"""

from __future__ import annotations

import colorsys
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from planning.mention import Mention
from schemas import Language, Scene
from schemas.shapes import bounds, footprint_radius, total_height

Reader = Callable[[str, Language], Mention]
"""Reads one alias of one language into the mention it makes."""

Row = tuple[str, ...]


@dataclass(frozen=True)
class Profile:
    """What the grounding knows about one scene object."""

    id: str
    kind: str
    head: str | None
    feats: frozenset[str]
    words: frozenset[str] = frozenset()
    also: frozenset[str] = frozenset()
    """Other kinds it may be called by: its shape's name, a kind some alias gives ("the blue plate": the washer)."""

    @property
    def dims(self) -> frozenset[str]:
        return frozenset(f.split(":")[0] for f in self.feats)


def profiles(scene: Scene, read: Reader) -> tuple[tuple[Row, ...], tuple[Profile, ...]]:
    """The rows of pegs and a profile of every part and fixed object of ``scene``."""
    rows = _rows(scene)
    said = {o.id: _said(scene, o.id, read) for o in scene.objects if o.kind in ("part", "fixed")}
    ranks = _ranks(scene, said)
    out = []
    for object_id, (head, feats, words, also) in said.items():
        obj = scene.object(object_id)
        feats = feats | ranks.get(object_id, frozenset()) | _colour(obj.appearance.rgba)
        for row in rows:
            if object_id in row:  # left, middle or right in the row of pegs
                feats |= {"pos:l" if row[0] == object_id else "pos:r" if row[-1] == object_id else "pos:m"}
            # its place counted from either end among the row's things of its kind ("the second peg from the
            # left" skips the shaft between the pegs)
            same = tuple(i for i in row if said[i][0] == head)
            if object_id in same and len(same) >= 2:
                k = same.index(object_id)
                feats |= {f"from_l:{k + 1}", f"from_r:{len(same) - k}"} | (
                    {"rank:last"} if k == len(same) - 1 else set()
                )
        digits = re.findall(r"(\d+)$", object_id)
        if digits and not any(f.startswith("idx:") for f in feats):
            feats = feats | {f"idx:{int(digits[0])}"}
        out.append(Profile(object_id, obj.kind, head, frozenset(feats), words, also))
    return rows, tuple(out)


Said = tuple[str | None, frozenset[str], frozenset[str], frozenset[str]]


def _said(scene: Scene, object_id: str, read: Reader) -> Said:
    """The kind, modifiers, unknown words and other kinds an object's aliases give it; its shape's name
    votes for its kind when the scene has a noun of that name."""
    obj = scene.object(object_id)
    heads: list[str] = []
    feats: set[str] = set()
    words: set[str] = set()
    for language, names in obj.aliases.items():
        for name in names:
            m = read(name, language)
            if m.head and m.head != "one":
                heads.append(m.head)
            for alts in m.feats:
                if len(alts) == 1:
                    feats |= alts
            words |= set(m.words)
    if obj.geometry.shape in scene.words.nouns:
        heads.append(obj.geometry.shape)
    head = max(sorted(set(heads)), key=heads.count) if heads else None
    return head, frozenset(feats), frozenset(words), frozenset(heads) - {head}


def _ranks(scene: Scene, said: dict[str, Said]) -> dict[str, frozenset[str]]:
    """Size (``size:l/m/s``) and length (``len:l/s``) among the movable parts of one kind. A part its aliases
    set apart by a modifier of the scene (the double gear) is no member of the ranking."""
    kinds: dict[str, list[str]] = {}
    for object_id, (head, feats, _, _) in said.items():
        if head and scene.object(object_id).kind == "part" and not any(f.startswith("mod:") for f in feats):
            kinds.setdefault(head, []).append(object_id)
    out: dict[str, frozenset[str]] = {}
    for members in kinds.values():
        size = _ranked(members, lambda i: _size(scene, i), ("size:s", "size:m", "size:l"))
        length = _ranked(members, lambda i: _length(scene, i), ("len:s", "", "len:l"))
        for object_id in members:
            out[object_id] = frozenset(f for f in (size.get(object_id), length.get(object_id)) if f)
    return out


def _ranked(
    members: Sequence[str], key: Callable[[str], tuple[float, float]], names: tuple[str, str, str]
) -> dict[str, str]:
    """Smallest, in between and largest of ``members`` by ``key``; nothing when the two ends are equal."""
    if len(members) < 2:
        return {}
    order = sorted(members, key=key)
    if key(order[0]) == key(order[-1]):
        return {}
    return {i: names[0] if i == order[0] else names[2] if i == order[-1] else names[1] for i in order}


def _size(scene: Scene, object_id: str) -> tuple[float, float]:
    geometry = scene.object(object_id).solid
    return (round(footprint_radius(geometry), 4), round(total_height(geometry), 4))


def _length(scene: Scene, object_id: str) -> tuple[float, float]:
    geometry = scene.object(object_id).solid
    hx, hy, h = bounds(geometry)
    return (round(max(2 * hx, 2 * hy, h), 4), round(h, 4))


def _rows(scene: Scene) -> tuple[Row, ...]:
    """Fixed pegs standing side by side, left to right (+y is the demonstrator's left; see the scene spec)."""
    pegs = sorted((-o.pose.position[1], o.id) for o in scene.objects if o.kind == "fixed" and o.pegs())
    return (tuple(i for _, i in pegs),) if len(pegs) >= 2 else ()


HUES: tuple[tuple[float, str], ...] = (
    (15, "red"),
    (35, "orange"),
    (70, "yellow"),
    (165, "green"),
    (260, "blue"),
    (345, "purple"),
    (360, "red"),
)
"""Upper hue bounds (degrees) of the colour names a narrator uses; brass (hue ≈ 41°) reads as yellow."""


def _colour(rgba: tuple[float, float, float, float]) -> frozenset[str]:
    """The colour name of an object's base colour (``col:blue``); greys, black and white by brightness."""
    h, s, v = colorsys.rgb_to_hsv(*rgba[:3])
    if s < 0.25:
        return frozenset({"col:white" if v > 0.85 else "col:black" if v < 0.2 else "col:grey"})
    return frozenset({f"col:{next(name for bound, name in HUES if h * 360 < bound)}"})
