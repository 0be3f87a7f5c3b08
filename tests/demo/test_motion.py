"""Kinematic demonstration motion: timed to the sentences, still between steps, ending at the goals."""

from __future__ import annotations

import numpy as np
import pytest

from demo.audio import parse_steps
from demo.motion import CARRY_Z, STILL_GAP_S, Grip, Placement, plan_motion, step_windows, yaw_quat
from demo.values import Sentence

STEPS = parse_steps("insert gear1 shaft1; insert compound_gear shaft2; engage gear2 compound_gear")
SENTENCES = (
    Sentence(text="Take the large gear.", start_s=0.5, end_s=1.8, step=0),
    Sentence(text="Put it on the left shaft.", start_s=2.6, end_s=4.0, step=0),
    Sentence(text="Looks good.", start_s=5.0, end_s=5.6, step=None),
    Sentence(text="Double gear onto the middle shaft.", start_s=6.5, end_s=8.5, step=1),
    Sentence(text="Medium gear onto the double gear.", start_s=9.2, end_s=11.0, step=2),
)
DURATION = 11.5
REST = Placement((0.75, 0.0, 0.35))


@pytest.fixture(scope="module")
def plan():
    starts = {
        "gear1": Placement((0.38, 0.22, 0.0), yaw_quat(0.3)),
        "compound_gear": Placement((0.30, 0.05, 0.0), yaw_quat(-0.4)),
        "gear2": Placement((0.30, -0.12, 0.0), yaw_quat(0.9)),
    }
    goals = (
        Placement((0.55, 0.085, 0.012)),
        Placement((0.55, 0.0, 0.012)),
        Placement((0.55, 0.0, 0.036), yaw_quat(0.2)),
    )
    grips = {p: Grip(height=0.03, spread=0.04) for p in starts}
    return plan_motion(STEPS, SENTENCES, DURATION, starts=starts, goals=goals, grips=grips, rest=REST)


def test_windows_start_at_the_first_sentence_and_leave_still_gaps() -> None:
    windows = step_windows(STEPS, SENTENCES, DURATION)
    assert [w[0] for w in windows] == [0.5, 6.5, 9.2]
    assert windows[0][1] == pytest.approx(5.0)  # end of its last sentence + 1 s, the null sentence ignored
    for (_, end), (nxt, _) in zip(windows, [*windows[1:], (DURATION, 0.0)], strict=True):
        assert end <= nxt - STILL_GAP_S + 1e-9


def test_unspoken_step_gets_a_window_between_its_neighbours() -> None:
    sentences = (SENTENCES[0], SENTENCES[4])
    windows = step_windows(STEPS, sentences, DURATION)
    assert windows[0][0] == 0.5 and windows[2][0] == 9.2
    assert windows[0][1] < windows[1][0] < windows[1][1] < windows[2][0]


def test_parts_move_only_in_their_window_and_end_at_their_goals(plan) -> None:
    parts, hand = plan.at(0.2)
    assert parts == {} and hand.palm == REST
    mid = plan.steps[0].time(0.5)
    parts, hand = plan.at(mid)
    assert parts["gear1"].pos[2] == pytest.approx(CARRY_Z, abs=1e-6)  # carried high over the shafts
    assert hand.palm.pos[2] > parts["gear1"].pos[2]
    parts, hand = plan.at(DURATION)
    assert hand.palm == REST
    assert {p: q.pos for p, q in parts.items()} == {
        "gear1": (0.55, 0.085, 0.012),
        "compound_gear": (0.55, 0.0, 0.012),
        "gear2": (0.55, 0.0, 0.036),
    }
    assert [t.settled_s for t in plan.timings()] == sorted(t.settled_s for t in plan.timings())


def test_scene_is_still_between_steps(plan) -> None:
    t_a, t_b = plan.steps[0].t1 + 0.01, plan.steps[1].t0 - 0.01
    a, b = plan.at(t_a), plan.at(t_b)
    assert a == b


def test_motion_is_continuous(plan) -> None:
    prev = None
    for t in np.arange(0.0, DURATION, 1 / 60):
        parts, hand = plan.at(float(t))
        now = np.array([*hand.palm.pos, *(c for p in sorted(parts) for c in parts[p].pos)])
        if prev is not None and len(prev) == len(now):
            assert np.abs(now - prev).max() < 0.05, t  # < 3 m/s at 60 Hz: no teleporting
        prev = now


def test_lowering_is_vertical_onto_the_goal(plan) -> None:
    m = plan.steps[0]
    for f in np.linspace(0.63, 0.82, 8):
        parts, _ = plan.at(m.time(float(f)))
        assert parts["gear1"].pos[:2] == pytest.approx(m.goal.pos[:2], abs=1e-9)
