"""``insert``, ``engage``, ``place`` and ``put_down``: carry the held part to a goal, let go, check the relation
the action promises."""

from __future__ import annotations

from sim import relations
from sim.parts import bore_clearance
from skills.base import SUCCESS, Program, Skill, SkillStatus, failure
from skills.carry import carry_and_release
from skills.goals import ReleaseGoal, engage_goal, insert_goal, place_goal
from skills.retrieve_pose import LOOKED, look_for

PLACE_TOL = 0.003
"""Largest horizontal error of a placed part over its target before lowering (m)."""
PUT_DOWN_TOL = 0.01
"""Largest horizontal error of a part over its spot on the table before lowering (m)."""


class ReleaseSkill(Skill):
    """Carry the held part to a goal and let go, then check the relation the action promises."""

    relation = ""
    """the predicate that holds between the part and the target once released ('' for none)"""

    def goal(self, part: str, target: str) -> ReleaseGoal | str:
        """Where the part goes, or the name of the pose that is missing."""
        raise NotImplementedError

    def unfit(self, part: str, target: str) -> str | None:
        """Why the part can never go there (the scene spec says so), or None."""
        return None

    def tolerance(self, part: str, target: str) -> float:
        """The largest horizontal error of the part over its goal before it is lowered (m)."""
        return bore_clearance(self.robot.scene.object(part), self.robot.scene.object(target))

    def carry_yaw(self, goal: ReleaseGoal) -> float | None:
        """The tool's yaw while it carries the part (None: keep the grasp's): a round part, whose yaw is free,
        is carried at the home wrist, clear of whatever stands beside a shaft."""
        return self.robot.home_yaw() if goal.yaw is None else None

    def program(self) -> Program:
        tool, part = self.args[:2]
        target = self.args[2] if len(self.args) > 2 else ""
        robot = self.robot
        if robot.held != part or robot.mounted != tool:
            return failure("invalid", f"{tool!r} does not hold {part!r} (holds {robot.held!r})")
        why = self.unfit(part, target)
        if why is not None:
            return failure("invalid", why)
        goal = self.goal(part, target)
        if isinstance(goal, str) and (yield from look_for(robot, self.poses, goal)) is not None:
            goal = self.goal(part, target)  # in-skill recovery: seen again with the view clear
        if isinstance(goal, str):
            return failure("pose_unknown", f"no pose for {goal!r} ({LOOKED})")
        status = yield from carry_and_release(
            self, goal, align_tol=self.tolerance(part, target), tcp_yaw=self.carry_yaw(goal)
        )
        return status if status.reason is not None else self._holds(part, target)

    def _holds(self, part: str, target: str) -> SkillStatus:
        if not self.relation:
            return SUCCESS
        facts = relations.geometric_relations(self.robot.scene, self.poses.pose)
        if relations.fact(self.relation, part, target) in facts:
            return SUCCESS
        said = self.relation.removeprefix("is_").replace("_", " ")
        return failure("misaligned_insertion", f"{part!r} is not {said} {target!r} after release")


class Insert(ReleaseSkill):
    """``insert(tool, part, target)``: lower the held part's hole over the peg's axis until it rests on the
    plate or the stack."""

    action = "insert"
    relation = "is_inserted_to"

    def unfit(self, part: str, target: str) -> str | None:
        """A hole narrower than the peg."""
        return None if self.tolerance(part, target) > 0 else f"the bore of {part!r} does not fit {target!r}"

    def goal(self, part: str, target: str) -> ReleaseGoal | str:
        """Over the peg's axis, resting on the plate or the stack."""
        return insert_goal(self.poses, self.robot.scene, part, target)


class Engage(ReleaseSkill):
    """``engage(tool, part, target, shaft)``: stack the held gear coaxially onto the target gear, on the
    shaft, so that they mesh."""

    action = "engage"
    relation = "is_engaged_with"

    def goal(self, part: str, target: str) -> ReleaseGoal | str:
        """On the target gear's top, coaxial with its shaft."""
        return engage_goal(self.poses, self.robot.scene, target, self.args[3])

    def tolerance(self, part: str, target: str) -> float:
        """The bore's clearance on the shaft."""
        return super().tolerance(part, self.args[3])


class Place(ReleaseSkill):
    """``place(tool, part, target)``: lay the held part onto the target's support surface, aligned with it."""

    action = "place"
    relation = "is_placed_on"

    def goal(self, part: str, target: str) -> ReleaseGoal | str:
        """On the target's support surface, aligned with it."""
        return place_goal(self.poses, self.robot.scene, part, target)

    def tolerance(self, part: str, target: str) -> float:
        """A fixed few millimetres: a support face has no bore."""
        return PLACE_TOL

    def carry_yaw(self, goal: ReleaseGoal) -> float | None:
        """As held: the goal says the part's yaw, or it keeps it."""
        return None


class PutDown(ReleaseSkill):
    """``put_down(tool, part)``: set the held part down on the table at its spot from the scene spec."""

    action = "put_down"

    def goal(self, part: str, target: str) -> ReleaseGoal | str:
        """Its initial pose in the scene."""
        x, y, z = self.robot.scene.object(part).pose.position
        return ReleaseGoal((x, y), z, z + 0.03)

    def tolerance(self, part: str, target: str) -> float:
        """A table spot needs no precision."""
        return PUT_DOWN_TOL

    def carry_yaw(self, goal: ReleaseGoal) -> float | None:
        """As held."""
        return None
