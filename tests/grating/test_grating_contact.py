"""The grating contact model tick by tick (pure numpy, no simulator): the band, Archard-like removal,
the break and the stall of a too-compliant drive."""

import numpy as np
import pytest

from sim.tasks.grating.contact import GratingContact
from sim.tasks.grating.materials import material

DT = 0.001


def _contact(name="carrot") -> GratingContact:
    return GratingContact(material(name), radius_m=0.011, length_m=0.18)


def _press_depth(c: GratingContact, force_N: float) -> float:
    return force_N / c.k_n


def _kinematic_pass(c: GratingContact, force_N: float, x0=-0.005, x1=0.135, speed=0.08, t0=0.0) -> float:
    """Press at `force_N` (a fixed penetration), slide from x0 to x1, lift; returns the end time."""
    d = _press_depth(c, force_N)
    t = t0
    for _ in range(100):  # press, standing still
        c.step(t, np.array([x0, 0.0, -d]), np.zeros(3), DT)
        t += DT
    x = x0
    while x < x1:
        x += speed * DT
        c.step(t, np.array([x, 0.0, -d]), np.array([speed, 0.0, 0.0]), DT)
        t += DT
    for _ in range(100):  # lifted off
        c.step(t, np.array([x, 0.0, 0.01]), np.zeros(3), DT)
        t += DT
    return t


def test_below_the_bite_force_the_blades_do_not_cut():
    c = _contact()
    _kinematic_pass(c, 0.6 * c.mat.bite_force_N)
    assert c.removed_m == 0.0
    assert c.summary()["passes"] == 1 and c.summary()["successful_passes"] == 0


def test_a_pass_at_the_band_middle_shortens_by_about_two_mm_and_counts():
    c = _contact()
    _kinematic_pass(c, c.mat.band_middle_N)
    s = c.summary()
    assert s["passes"] == 1 and s["successful_passes"] == 1 and s["sp_ratio"] == 1.0
    assert c.removed_m == pytest.approx(0.002, rel=0.1)
    assert s["grated_mass_g"] == pytest.approx(1000 * c.mat.density_kg_m3 * np.pi * 0.011**2 * c.removed_m)


def test_removal_grows_with_normal_force_and_sliding_distance():
    light, heavy, short = _contact(), _contact(), _contact()
    _kinematic_pass(light, 8.0)
    _kinematic_pass(heavy, 16.0)
    _kinematic_pass(short, 8.0, x1=0.065)
    assert heavy.removed_m == pytest.approx(2.0 * light.removed_m, rel=0.05)
    assert short.removed_m == pytest.approx(0.5 * light.removed_m, rel=0.1)
    assert short.summary()["successful_passes"] == 0  # half the blade rows is not a pass


def test_a_sustained_force_above_the_break_force_breaks_and_then_nothing_touches():
    c = _contact("cucumber")
    d = _press_depth(c, 1.3 * c.mat.break_force_N)
    t = 0.0
    for _ in range(200):
        c.step(t, np.array([0.05, 0.0, -d]), np.zeros(3), DT)
        t += DT
    assert c.broken and c.break_time_s is not None
    assert c.step(t, np.array([0.05, 0.0, -d]), np.zeros(3), DT).tolist() == [0.0, 0.0, 0.0]


def test_an_impact_peak_shorter_than_the_break_time_constant_does_not_break():
    c = _contact("cucumber")
    d_peak = _press_depth(c, 2.0 * c.mat.break_force_N)
    d_hold = _press_depth(c, 0.5 * c.mat.break_force_N)
    t = 0.0
    for k in range(300):
        d = d_peak if k < 3 else d_hold
        c.step(t, np.array([0.05, 0.0, -d]), np.zeros(3), DT)
        t += DT
    assert not c.broken


def test_softer_vegetables_break_at_lower_force():
    assert material("cucumber").break_force_N < material("carrot").break_force_N
    assert material("zucchini").break_force_N < material("carrot").break_force_N


def _driven_pass(c: GratingContact, drive_N_m: float, force_N: float, mass_kg=2.0, speed=0.08,
                 length=0.15) -> None:
    """A point mass on the grater pulled along x by a spring of stiffness `drive_N_m` (the arm's
    stiffness along the grater) whose anchor moves from 0 to `length` at `speed`, then stays; pressed
    with `force_N` at a fixed depth. Semi-implicit Euler at 1 kHz, with the arm's critical damping."""
    d = _press_depth(c, force_N)
    x, v, t = 0.0, 0.0, 0.0
    damping = 2.0 * np.sqrt(drive_N_m * mass_kg)
    for _ in range(3000):
        ref = min(length, speed * t)
        f = c.step(t, np.array([x, 0.0, -d]), np.array([v, 0.0, 0.0]), DT)
        a = (drive_N_m * (ref - x) + damping * ((speed if ref < length else 0.0) - v) + f[0]) / mass_kg
        v += a * DT
        x += v * DT
        t += DT
    for _ in range(100):
        c.step(t, np.array([x, 0.0, 0.01]), np.zeros(3), DT)
        t += DT


def test_a_stiff_drive_along_the_grater_completes_the_pass():
    c = _contact()
    _driven_pass(c, drive_N_m=2500.0, force_N=12.0)
    s = c.summary()
    assert s["successful_passes"] == 1 and s["stalled_passes"] == 0


def test_a_too_compliant_drive_catches_on_the_blades_and_stalls():
    c = _contact()
    _driven_pass(c, drive_N_m=100.0, force_N=12.0)
    s = c.summary()
    assert s["successful_passes"] == 0 and s["stalled_passes"] == 1


def test_a_touch_down_that_bounces_off_before_the_stroke_is_no_pass():
    c = _contact()
    d = _press_depth(c, 6.0)
    t = 0.0
    for _ in range(80):  # 80 ms pressed where it touched down, no sliding
        c.step(t, np.array([0.0, 0.0, -d]), np.zeros(3), DT)
        t += DT
    for _ in range(80):  # off again
        c.step(t, np.array([0.0, 0.0, 0.002]), np.zeros(3), DT)
        t += DT
    assert c.summary()["passes"] == 0
    _kinematic_pass(c, c.mat.band_middle_N, t0=t)
    assert c.summary()["passes"] == 1 and c.summary()["successful_passes"] == 1
