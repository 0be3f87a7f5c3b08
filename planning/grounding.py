"""Ground noun phrases in the scene: object profiles built from aliases and geometry, and scores.

An object's *profile* (:mod:`planning.profiles`) is what the scene's vocabulary reads from its aliases
in every language (``left shaft`` → kind shaft, pos:l; ``gear one`` → idx:1) plus what its geometry
and looks say (size among its kind, place in the row of pegs, colour). A *mention* is what the
narration said ("the little one" → size:s). The score of a mention against a profile rewards shared
features and penalises contradictions in the same dimension, so a synonym the scene's words list works
in every alias, and a word they do not know can still match an alias word.

Fixed objects of one kind standing side by side (the shafts) form a *row*, ordered left to right by
the scene's geometry: it gives each its place counted from either end (``from_l:2``, ``rank:last``)
and the neighbours a relative place ("next to the big gear", "rechts neben der mittleren") is
measured against.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from planning.events import mentions_in
from planning.mention import Mention
from planning.profiles import Profile, profiles
from planning.text import tokenize
from planning.vocabulary import Vocabulary, vocabulary
from schemas import Domain, Language, Scene, Subtask

HEAD_MATCH = 2.0
HEAD_CLASH = -3.0
ALSO_MATCH = 1.0
"""A noun that is one of an object's other kinds (its shape's name): it fits, less than its own kind."""
FEAT_MATCH = 1.5
FEAT_CLASH = -1.5
FEAT_UNSUPPORTED = -0.5
WORD_MATCH = 1.0
FUZZY = 0.5
"""Weight of a head word that was only heard as a sound-alike."""
REL_MATCH = 2.0
REL_CLASH = -2.0
"""Weight of a relative place ("next to the big gear") that holds, or does not, for a candidate."""


@dataclass(frozen=True)
class Grounding:
    """Profiles of the movable parts and fixed objects of a scene, with the domain's feasibility."""

    profiles: tuple[Profile, ...]
    feasible: frozenset[tuple[str, str, str]] = field(default_factory=frozenset)
    skills: tuple[str, ...] = ()
    target_kinds: tuple[tuple[str, tuple[str, ...]], ...] = ()
    rows: tuple[tuple[str, ...], ...] = ()
    """Fixed objects of one kind side by side, left to right (the shafts)."""
    vocabulary: Vocabulary | None = None
    """The words this scene and domain are narrated with (None: the grounding was built by hand)."""

    @property
    def vocab(self) -> Vocabulary:
        """The vocabulary, which every grounding built by :func:`build` has."""
        if self.vocabulary is None:
            raise ValueError("this grounding was built without a vocabulary; use planning.grounding.build")
        return self.vocabulary

    def parts(self) -> tuple[Profile, ...]:
        return tuple(p for p in self.profiles if p.kind == "part")

    def profile(self, object_id: str) -> Profile:
        for p in self.profiles:
            if p.id == object_id:
                return p
        raise KeyError(object_id)

    def fixed_kind(self, head: str | None) -> bool:
        """True when ``head`` names a kind of thing the scene has only fixed ones of (its pegs, say)."""
        kinds = {p.kind for p in self.profiles if head is not None and p.head == head}
        return kinds == {"fixed"}

    def targets(self, skill: str) -> tuple[Profile, ...]:
        kinds = dict(self.target_kinds).get(skill, ())
        return tuple(p for p in self.profiles if p.kind in kinds)

    def row_of(self, object_id: str) -> tuple[str, ...] | None:
        return next((row for row in self.rows if object_id in row), None)


def score(mention: Mention | None, profile: Profile) -> float:
    """How well a mention fits an object: positive when it fits, negative when it contradicts."""
    if mention is None:
        return 0.0
    s = 0.0
    if mention.head is not None:
        fit = HEAD_MATCH if mention.head == profile.head else ALSO_MATCH if mention.head in profile.also else HEAD_CLASH
        s += fit * (FUZZY if mention.fuzzy else 1.0)
    for alts in mention.feats:
        if alts & profile.feats:
            s += FEAT_MATCH
        elif {a.split(":")[0] for a in alts} & profile.dims:
            s += FEAT_CLASH
        else:
            s += FEAT_UNSUPPORTED
    s += sum(WORD_MATCH for w in mention.words if w in profile.words)
    return s


def relate(
    mention: Mention | None, profile: Profile, grounding: Grounding, where: Mapping[str, str] | None = None
) -> float:
    """How well a candidate fits a mention's relative place. ``where`` maps the parts placed so far to the
    fixed object they sit on, so "the shaft next to the big gear" is measured from the big gear's shaft.
    A side whose landmark cannot be placed ("to the left of the plate") reads as that side of the row."""
    if mention is None or mention.rel is None:
        return 0.0
    row = grounding.row_of(profile.id)
    if row is None:
        return 0.0
    kind, i = mention.rel.kind, row.index(profile.id)
    if kind == "between":
        return REL_MATCH if 0 < i < len(row) - 1 else REL_CLASH
    anchor = _anchor(mention.rel.landmark, grounding, where or {})
    if anchor is None or anchor not in row:
        if kind in ("l", "r"):
            return REL_MATCH if f"pos:{kind}" in profile.feats else REL_CLASH
        return 0.0
    j = row.index(anchor)
    farthest = max(abs(k - j) for k in range(len(row)))
    fits = {"next": abs(i - j) == 1, "far": abs(i - j) == farthest, "l": i == j - 1, "r": i == j + 1}.get(kind, False)
    return REL_MATCH if fits else REL_CLASH


def _anchor(landmark: Mention | None, grounding: Grounding, where: Mapping[str, str]) -> str | None:
    """The fixed object a landmark phrase stands for: itself, or where the part it names was put."""
    if landmark is None:
        return None
    ranked = sorted(((score(landmark, p), p.id) for p in grounding.profiles), reverse=True)
    if not ranked or ranked[0][0] <= 0 or (len(ranked) > 1 and ranked[1][0] == ranked[0][0]):
        return None  # "the other two", or nothing this scene has
    best = grounding.profile(ranked[0][1])
    return best.id if best.kind == "fixed" else where.get(best.id)


def build(scene: Scene, domain: Domain) -> Grounding:
    """Profiles of every part and fixed object of the scene, and the (skill, part, target) triples
    the scene's static constraints allow."""
    vocab = vocabulary(scene, domain)
    rows, found = profiles(scene, lambda text, language: mention_of(text, language, vocab))
    facts = {(f.predicate, f.args) for f in scene.constraints}
    feasible: set[tuple[str, str, str]] = set()
    target_kinds: list[tuple[str, tuple[str, ...]]] = []
    for skill in domain.skills:
        action = domain.action(skill.action)
        kinds = action.param(skill.target_param).kinds
        target_kinds.append((skill.name, tuple(kinds)))
        checks = [
            a
            for a in action.preconditions
            if domain.predicate(a.predicate).category == "constraint"
            and set(a.args) <= {skill.part_param, skill.target_param}
        ]
        for part in (p for p in found if p.kind == "part"):
            for target in (p for p in found if p.kind in kinds and p.id != part.id):
                binding = {skill.part_param: part.id, skill.target_param: target.id}
                if all((a.predicate, tuple(binding.get(x, x) for x in a.args)) in facts for a in checks):
                    feasible.add((skill.name, part.id, target.id))
    skills = tuple(s.name for s in domain.skills)
    return Grounding(found, frozenset(feasible), skills, tuple(target_kinds), rows, vocab)


def is_feasible(grounding: Grounding, subtask: Subtask) -> bool:
    """Whether the scene's constraints allow this subtask at all."""
    return (subtask.skill, subtask.part, subtask.target) in grounding.feasible


def mention_of(text: str, language: Language, vocab: Vocabulary) -> Mention:
    """The mention a short noun phrase makes (used for aliases; the parser builds its own)."""
    found = mentions_in(tokenize(text, language, vocab), language)
    out = Mention(text=text)
    for m in found:
        out = out.merged(m) if not out.empty else m
    return out
