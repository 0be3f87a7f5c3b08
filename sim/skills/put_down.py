"""``put_down(tool, part)``: set the held part down on the table at its spot from the scene spec."""

from __future__ import annotations

from sim.skills.base import Program, Skill, failure
from sim.skills.release import carry_and_release


class PutDown(Skill):
    """Lower the held part onto the table at its home spot (the scene's initial pose) and release it."""

    action = "put_down"

    def program(self) -> Program:
        tool, part = self.args
        robot = self.robot
        if robot.held != part or robot.mounted != tool:
            return failure("invalid", f"{tool!r} does not hold {part!r} (holds {robot.held!r})")
        x, y, z = robot.world.scene.object(part).pose.position
        status = yield from carry_and_release(self, (x, y), z, z + 0.03, None, align_tol=0.01)
        return status
