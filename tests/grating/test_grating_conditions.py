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


def _press_then(ctx, cond, force_N, then, t0=0.0):
    """Ticks at 100 Hz: 0.3 s pressing with `force_N` at 45 mm over the plate, then `then(k)` ->
    (position, force) per tick; returns the time of the first tick the condition holds (or None)."""
    for k in range(30):
        ctx.robot.put([0.05, 0.0, 0.045], f_grater=(0.0, 0.0, force_N), t=t0 + 0.01 * k)
        assert not cond.holds(ctx)
    for k in range(60):
        p, f = then(k)
        ctx.robot.put(p, f_grater=(0.0, 0.0, f), t=t0 + 0.3 + 0.01 * k)
        if cond.holds(ctx):
            return round(0.01 * k, 3)
    return None


def test_vegetable_broken_when_the_force_collapses_and_the_surface_stays_away():
    ctx, cond = Ctx(), VegetableBroken()  # confirm_s 0.2
    fired = _press_then(ctx, cond, 20.0, lambda k: ([0.05 + 0.001 * k, 0.0, 0.044], 0.0))
    assert fired == 0.2
    assert "fell from 20.0 N" in cond.reason(ctx)
    cond.reset()  # the wrist's reading rings with the tool's inertia after the fall: still a break
    ringing = [-0.7, -3.7, -0.7, 2.2, 0.8, -0.3, 0.5]
    assert _press_then(ctx, cond, 30.0, lambda k: ([0.05, 0.0, 0.044], ringing[k] if k < 7 else 0.0)) == 0.2


def test_vegetable_broken_not_on_a_lift_a_bounce_a_slow_unload_or_off_the_plate():
    ctx, cond = Ctx(), VegetableBroken()
    # a lift: the force falls at once, but the tool moves away from the surface
    assert _press_then(ctx, cond, 20.0, lambda k: ([0.05, 0.0, 0.045 + 0.002 * k], 0.0)) is None
    cond.reset()
    # a bounce: contact again within confirm_s
    assert _press_then(ctx, cond, 20.0, lambda k: ([0.05, 0.0, 0.045], 0.0 if k < 10 else 5.0)) is None
    cond.reset()
    # unloading over 0.1 s (the force released by the controller) is no collapse
    unload = lambda k: ([0.05, 0.0, 0.045], max(0.0, 20.0 - 2.0 * (k + 1)))  # noqa: E731
    assert _press_then(ctx, cond, 20.0, unload) is None
    cond.reset()
    # a small force that vanishes (a touch) is no break
    assert _press_then(ctx, cond, 5.0, lambda k: ([0.05, 0.0, 0.044], 0.0)) is None
    cond.reset()
    # the end slid off the plate: not over the grater any more
    assert _press_then(ctx, cond, 20.0, lambda k: ([0.40, 0.0, 0.044], 0.0)) is None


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
