"""The grating conditions on a robot double: what the robot measures and the located grater frame."""

from dataclasses import dataclass

import numpy as np

from skills.grating.conditions import PassStalled, VegetableBroken

R_G = np.array([[np.cos(0.44), 0.0, np.sin(0.44)], [0.0, 1.0, 0.0], [-np.sin(0.44), 0.0, np.cos(0.44)]])
GRATER = {"rotation": R_G.tolist(), "translation": [0.45, -0.2, 0.11]}


@dataclass
class StateDouble:
    t_s: float
    tool_position_m: np.ndarray
    tool_twist: np.ndarray
    wrench_external: np.ndarray


class RobotDouble:
    """Test double of a robot whose state is set by the test."""

    def __init__(self):
        self.s = StateDouble(0.0, np.zeros(3), np.zeros(6), np.zeros(6))

    def state(self):
        return self.s

    def put(self, p_grater, v_grater=(0, 0, 0), f_grater=(0, 0, 0), t=0.0):
        self.s = StateDouble(t, R_G @ np.asarray(p_grater, float) + GRATER["translation"],
                             np.r_[R_G @ np.asarray(v_grater, float), 0, 0, 0],
                             np.r_[R_G @ np.asarray(f_grater, float), 0, 0, 0])


class Ctx:
    def __init__(self):
        self.robot = RobotDouble()
        self.blackboard = {"grater": GRATER}


def test_vegetable_broken_only_over_the_plate_and_closer_than_a_whole_vegetable():
    ctx, cond = Ctx(), VegetableBroken()
    ctx.robot.put([0.05, 0.0, 0.045])  # grating: the vegetable's end on the surface
    assert not cond.holds(ctx)
    ctx.robot.put([0.05, 0.0, 0.012])  # the end is gone
    assert cond.holds(ctx) and "12.0 mm" in cond.reason(ctx)
    ctx.robot.put([0.40, 0.0, 0.012])  # below the plane far from the plate: not over the grater
    assert not cond.holds(ctx)
    ctx.robot.put([0.05, 0.2, -0.05])
    assert not cond.holds(ctx)


def test_pass_stalled_needs_push_press_standstill_and_the_dwell():
    ctx, cond = Ctx(), PassStalled(dwell_s=0.5)
    caught = {"v_grater": (0.0005, 0, 0), "f_grater": (-8.0, 0.0, 10.0)}
    for k in range(5):
        ctx.robot.put([0.05, 0, 0.045], t=0.1 * k, **caught)
        assert not cond.holds(ctx)
    ctx.robot.put([0.05, 0, 0.045], t=0.5, **caught)
    assert cond.holds(ctx)
    ctx.robot.put([0.05, 0, 0.045], t=0.6, v_grater=(0.05, 0, 0), f_grater=(-8.0, 0.0, 10.0))  # sliding
    assert not cond.holds(ctx)
    cond.reset()
    for k in range(7):  # pushed but not pressed on the surface: not caught on the blades
        ctx.robot.put([0.05, 0, 0.08], t=1.0 + 0.1 * k, v_grater=(0, 0, 0), f_grater=(-8.0, 0, 0.2))
        assert not cond.holds(ctx)
