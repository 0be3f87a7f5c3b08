"""One skill per domain action, steppable: ``start()``, ``step() -> SkillStatus``, ``halt()``.

``SKILLS`` maps each domain action name to its skill class; construct one with
``SKILLS[action](robot, pose_source, *action_arguments)`` (arguments in the domain's order).
"""

from sim.skills.base import FailureReason, Skill, SkillState, SkillStatus
from sim.skills.change_tool import ChangeTool
from sim.skills.engage import Engage
from sim.skills.insert import Insert
from sim.skills.pick_up import PickUp
from sim.skills.place import Place
from sim.skills.put_down import PutDown
from sim.skills.retrieve_pose import RetrievePose

SKILLS: dict[str, type[Skill]] = {
    "change_tool": ChangeTool,
    "retrieve_pose": RetrievePose,
    "pick_up": PickUp,
    "put_down": PutDown,
    "insert": Insert,
    "engage": Engage,
    "place": Place,
}
"""Domain action name → skill class."""

__all__ = ["SKILLS", "FailureReason", "Skill", "SkillState", "SkillStatus"]
