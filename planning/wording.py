"""How a subtask is said in words, per language: the domain's ``says`` for its skill, the scene's names."""

from __future__ import annotations

from schemas import Domain, Language, Scene, Subtask

_SAYS_BY_VERB: dict[Language, str] = {
    "en": "{verb} the {part} onto the {target}",
    "de": "{part} auf {target} {verb}",
    "zh": "把{part}{verb}到{target}上",
}
"""How a subtask is worded when its skill has no ``says`` in the domain: with the skill's first verb."""


def describe(subtask: Subtask, language: Language, scene: Scene, domain: Domain) -> str:
    """A subtask in words: the skill's ``says`` in the domain (else its first verb), with the scene's first
    alias of each object in ``language``."""

    def name(object_id: str) -> str:
        aliases = scene.object(object_id).aliases.get(language, ())
        return aliases[0] if aliases else object_id.replace("_", " ")

    skill = domain.skill(subtask.skill)
    verb = (*skill.verbs.get(language, ()), skill.name)[0]
    template = skill.says.get(language) or _SAYS_BY_VERB[language].replace("{verb}", verb)
    return template.format(part=name(subtask.part), target=name(subtask.target))
