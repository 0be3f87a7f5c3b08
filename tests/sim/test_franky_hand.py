"""franky-sim's hand squeezes a gripped part with the force a grasp asks for (the FR3 study's slips)."""

from __future__ import annotations

from collections.abc import Iterator
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from execution.franka.cell import GRASP_FORCE
from sim.errors import SimError
from sim.franky_hand import squeeze_as_commanded
from sim.franky_world import add_gearset, gearset_elements
from sim.parts import grip
from specs import load_scene

FINGERS = ("robot0_left_finger", "robot0_right_finger")


@pytest.fixture
def cell() -> Iterator[SimpleNamespace]:
    """franky-sim's FR3 in the gearset world with the hand squeezing as commanded, without gravity (only the
    squeeze holds a part). Without :func:`squeeze_as_commanded` the 4.2 cm compound gear gets 41 N in all
    (franky-sim's 1,000 N/m spring over its half width), not 2 × 70 N."""
    from franky_sim.mujoco_simulator import MujocoSimulator

    scene = load_scene()
    with MujocoSimulator(enable_visualization=False) as sim:
        robot = sim.add_robot()
        squeeze_as_commanded(robot)
        add_gearset(sim.scene, sim.worldbody, gearset_elements(scene))
        sim._start()
        sim.model.opt.gravity[:] = 0.0
        yield SimpleNamespace(sim=sim, robot=robot, scene=scene, start=sim.data.qpos.copy())


def _squeeze(cell: SimpleNamespace, part: str) -> tuple[float, float]:
    """Open the hand, put ``part`` between the fingertips at its grip height, grasp as the FR3 cell does
    (close fully at ``GRASP_FORCE``) for 0.8 s; the fingers' total normal force on the part (N) and the width."""
    m, d, robot = cell.sim.model, cell.sim.data, cell.robot
    d.qpos[:] = cell.start  # the part squeezed before is back where it started
    for a in robot._finger_qpos_addrs:
        d.qpos[a] = 0.04
    mujoco.mj_forward(m, d)
    fingers = {m.body(name).id for name in FINGERS}
    pads = [g for g in range(m.ngeom) if m.geom_bodyid[g] in fingers and m.geom_contype[g]]
    centre = np.mean([d.geom_xpos[g] for g in pads], axis=0)
    tip = min(float(d.geom_xpos[g][2]) for g in pads)
    spec = grip(cell.scene.object(part), cell.scene.hand_tool())
    body = m.body(part).id
    adr = int(m.jnt_qposadr[m.body_jntadr[body]])
    d.qpos[adr : adr + 7] = [centre[0], centre[1], tip - 0.5 * (spec.z_low + spec.z_high), 1.0, 0.0, 0.0, 0.0]
    d.qvel[:] = 0.0
    robot.set_hand_goal(0.0, 0.05, GRASP_FORCE)
    for _ in range(800):  # 0.4 s to close onto a 4 cm part at the hand's 0.05 m/s, then settling
        robot._pre_step()
        mujoco.mj_step(m, d)
    force, f6 = 0.0, np.zeros(6)
    for k in range(d.ncon):
        c = d.contact[k]
        pair = {int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])}
        if body in pair and pair & fingers:
            mujoco.mj_contactForce(m, d, k, f6)
            force += abs(float(f6[0]))
    return force, robot.hand_width


def test_a_grasped_part_is_squeezed_with_the_commanded_force(cell: SimpleNamespace) -> None:
    tool = cell.scene.hand_tool()
    graspable = [f.args[1] for f in cell.scene.constraints if f.predicate == "can_manipulate" and f.args[0] == tool]
    held = {}
    for part in graspable:
        force, width = _squeeze(cell, part)
        if width > 0.005:  # the fingers stopped on the part (not every tier lines up with the fingertips)
            held[part] = force
    assert held, f"no part of {graspable} ended between the fingers"
    for part, force in held.items():  # each finger pushes with the force asked for, as the real hand does
        assert force == pytest.approx(2 * GRASP_FORCE, rel=0.05), (part, held)


def test_an_opening_still_ends_on_its_width() -> None:
    from franky_sim.mujoco_simulator import MujocoSimulator

    with MujocoSimulator(enable_visualization=False) as sim:
        robot = sim.add_robot()
        squeeze_as_commanded(robot)
        sim._start()
        robot.set_hand_goal(0.03, 0.05, GRASP_FORCE)
        widths = []
        for _ in range(2500):
            robot._pre_step()
            mujoco.mj_step(sim.model, sim.data)
            widths.append(robot.hand_width)
    assert widths[-1] == pytest.approx(0.03, abs=5e-4)
    assert np.ptp(widths[-300:]) < 1e-4  # settled, not ringing


def test_a_simulator_without_the_hand_gain_is_named() -> None:
    with pytest.raises(SimError, match=r"_kp_hand.*franky-sim==1\.0\.4"):
        squeeze_as_commanded(object())
