"""One skill per domain action, written once for every robot: ``start()``, ``step() -> SkillStatus``, ``halt()``.

``SKILLS`` maps each domain action name to its skill class; construct one with
``SKILLS[action](robot, pose_source, *action_arguments)`` (arguments in the domain's order), ``robot`` any
:class:`skills.robot.SkillRobot` (the simulated Panda :class:`sim.panda.Panda`, the FR3
:class:`execution.franka.cell.FrankaCell`).
"""

from skills.base import FailureReason, Skill, SkillState, SkillStatus
from skills.change_tool import ChangeTool
from skills.pick_up import PickUp
from skills.release import Engage, Insert, Place, PutDown
from skills.retrieve_pose import RetrievePose
from skills.robot import SkillRobot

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

__all__ = ["SKILLS", "FailureReason", "Skill", "SkillRobot", "SkillState", "SkillStatus"]
