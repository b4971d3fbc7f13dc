"""Analytic checks of the fracture-energy cutting model (sim.tasks.cutting.model)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.tasks.cutting.materials import Core, Skin, material
from sim.tasks.cutting.model import CuttingModel
from sim.tasks.cutting.shapes import TaperedCylinder

# Edge along object y, blade faces normal to x, spine up: a blade cutting across the object.
R_ACROSS = np.column_stack([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
DT = 1e-3


def frictionless(name: str, **changes):
    return material(name).with_changes(friction_coefficient=0.0, **changes)


def drive(model: CuttingModel, z0: float, z1: float, v_feed: float, v_slice: float = 0.0, y0: float = 0.0,
          x: float = 0.0):
    """Move the edge from height z0 to z1 at constant feed (and slice) speed; return per-step results."""
    steps, z, y = [], z0, y0
    direction = -1.0 if z1 < z0 else 1.0
    while (z - z1) * direction < 0.0:
        r = model.step([x, y, z], R_ACROSS, [0.0, v_slice, direction * v_feed], [0.0, 0.0, 0.0], DT)
        steps.append((z, r))
        z += direction * v_feed * DT
        y += v_slice * DT
    return steps


def test_pure_pressing_force_is_toughness_times_engaged_length():
    mat = frictionless("potato")
    model = CuttingModel(mat)
    sec = mat.shape.section(0.0)
    steps = drive(model, sec.z_top_m + 0.002, sec.z_center_m, v_feed=0.03)
    z, r = steps[-1]
    chord = 2.0 * sec.half_width_m * math.sqrt(1.0 - ((z - sec.z_center_m) / sec.half_height_m) ** 2)
    assert r.engaged_length_m == pytest.approx(chord, rel=0.03)
    assert r.push_N == pytest.approx(mat.toughness_J_m2 * r.engaged_length_m, rel=1e-6)
    assert r.force_N[2] == pytest.approx(r.push_N, rel=1e-9)  # no friction, no slicing
    assert r.slice_N == 0.0 and r.slice_ratio == 0.0


@pytest.mark.parametrize("xi", [0.5, 1.0, 3.0])
def test_slicing_reduces_push_force_by_one_plus_xi_squared(xi):
    mat = frictionless("potato")
    sec = mat.shape.section(0.0)
    v_feed = 0.03
    model = CuttingModel(mat)
    steps = drive(model, sec.z_top_m + 0.002, sec.z_center_m, v_feed, v_slice=xi * v_feed, y0=-0.045)
    r = steps[-1][1]
    w = r.engaged_length_m
    g = mat.toughness_J_m2 * w
    assert r.slice_ratio == pytest.approx(xi)
    assert r.push_N == pytest.approx(g / (1.0 + xi * xi), rel=1e-6)
    assert r.slice_N == pytest.approx(xi * g / (1.0 + xi * xi), rel=1e-6)
    assert r.force_N[1] < 0.0  # slice force opposes the slicing motion (+y)


def test_material_slice_ratio_cap_limits_the_slicing_gain():
    """A tissue's slice_ratio_max caps xi: slicing at xi = 3 then lowers the push only by 1 + cap^2."""
    mat = frictionless("potato", slice_ratio_max=0.3)
    sec = mat.shape.section(0.0)
    v_feed = 0.03
    model = CuttingModel(mat)
    steps = drive(model, sec.z_top_m + 0.002, sec.z_center_m, v_feed, v_slice=3.0 * v_feed, y0=-0.045)
    r = steps[-1][1]
    g = mat.toughness_J_m2 * r.engaged_length_m
    assert r.slice_ratio == pytest.approx(0.3)
    assert r.push_N == pytest.approx(g / (1.0 + 0.09), rel=1e-6)


def test_woody_carrot_variant_caps_the_slice_ratio():
    assert material("carrot_woody").slice_ratio_max == pytest.approx(0.3)
    assert material("carrot").slice_ratio_max is None


def test_crack_front_only_moves_down_under_random_motion():
    rng = np.random.default_rng(3)
    model = CuttingModel(material("carrot"))
    sec = model.material.shape.section(0.0)
    p = np.array([0.0, 0.0, sec.z_top_m + 0.003])
    fronts, areas = [], []
    for _ in range(1500):
        v = rng.normal(0.0, [0.002, 0.05, 0.03])
        v[2] -= 0.004  # drift downwards so that the blade does cut
        w = rng.normal(0.0, 0.2, 3)
        R = R_ACROSS @ _rot_z(rng.normal(0.0, 0.02))
        model.step(p, R, v, w, DT)
        p = p + v * DT
        p[2] = max(p[2], 0.0)
        if model.cuts:
            fronts.append(model.cuts[0].z_front_m.copy())
            areas.append(model.cuts[0].cut_area_m2)
    fronts = np.array(fronts)
    assert len(fronts) > 100 and areas[-1] > 0.0
    assert np.all(np.diff(fronts, axis=0) <= 0.0)
    assert np.all(np.diff(areas) >= 0.0)


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_reentering_an_existing_cut_costs_friction_only():
    model = CuttingModel(material("potato"))
    sec = model.material.shape.section(0.0)
    z_half = sec.z_center_m
    z_last = drive(model, sec.z_top_m + 0.002, z_half, v_feed=0.03)[-1][0]
    energy_after_cut = model.fracture_energy_J
    area_after_cut = model.cuts[0].cut_area_m2
    drive(model, z_last, sec.z_top_m + 0.005, v_feed=0.05)  # lift out
    back = drive(model, sec.z_top_m + 0.005, z_half + 0.001, v_feed=0.03)  # press back in
    assert model.fracture_energy_J == energy_after_cut
    assert model.cuts[0].cut_area_m2 == area_after_cut
    assert len(model.cuts) == 1
    assert all(r.push_N == 0.0 and r.slice_N == 0.0 for _, r in back)
    deep = back[-1][1]
    assert deep.embedded_area_m2 > 0.0 and deep.friction_N > 0.0
    assert deep.force_N[2] == pytest.approx(deep.friction_N, rel=1e-9)  # all of it is drag against the motion
    # going deeper than before cuts again
    more = drive(model, z_half + 0.001, z_half - 0.005, v_feed=0.03)
    assert more[-1][1].push_N > 0.0 and model.fracture_energy_J > energy_after_cut


@pytest.mark.parametrize("name,xi", [("potato", 0.0), ("potato", 1.5), ("cucumber", 1.0), ("carrot", 0.5)])
def test_work_of_fracture_forces_equals_toughness_times_area(name, xi):
    mat = material(name).with_changes(skin=None, core=None)
    model = CuttingModel(mat)
    x = 0.01
    sec = mat.shape.section(x)
    v_feed = 0.03
    steps = drive(model, sec.z_top_m + 0.002, sec.z_bottom_m - 0.002, v_feed, v_slice=xi * v_feed,
                  y0=-0.03, x=x)
    assert model.cut_through
    work = sum((r.push_N * v_feed + r.slice_N * xi * v_feed) * DT for _, r in steps)
    friction_work = sum(r.friction_power_W * DT for _, r in steps)
    expected = mat.toughness_J_m2 * sec.area_m2
    assert model.fracture_energy_J == pytest.approx(expected, rel=0.02)  # the whole section is cut
    assert 0.0 < model.torn_energy_J < 0.1 * expected  # the last millimetre tears
    assert work == pytest.approx(model.fracture_energy_J - model.torn_energy_J, rel=0.01)
    total = sum(-(r.force_N @ np.array([0.0, xi * v_feed, -v_feed])) * DT for _, r in steps)
    assert total == pytest.approx(work + friction_work, rel=1e-6)


def test_cut_through_then_no_fracture_force_below_the_object():
    mat = frictionless("cucumber")
    model = CuttingModel(mat)
    sec = mat.shape.section(0.0)
    through, push = [], []
    z = sec.z_top_m + 0.002
    while z > -0.003:  # the board would stop the blade at z = 0; the model alone lets it pass
        r = model.step([0.0, 0.0, z], R_ACROSS, [0.0, 0.0, -0.03], np.zeros(3), DT)
        through.append(model.cut_through)
        push.append(r.push_N)
        z -= 0.03 * DT
    assert model.cut_through
    assert model.crack_depth_m == pytest.approx(sec.z_top_m - sec.z_bottom_m, abs=1e-4)
    assert model.cut_fraction == pytest.approx(1.0)
    first = through.index(True)
    assert 0 < first < len(through) - 1
    assert max(push[:first]) > 1.0
    assert all(p == 0.0 for p in push[first + 1:])


def peak_push(mat, x=0.0, v_feed=0.03):
    model = CuttingModel(mat)
    sec = mat.shape.section(x)
    steps = drive(model, sec.z_top_m + 0.002, sec.z_bottom_m - 0.001, v_feed, x=x)
    depth = np.array([sec.z_top_m - z for z, _ in steps]) / (sec.z_top_m - sec.z_bottom_m)
    push = np.array([r.push_N for _, r in steps])
    return depth, push


def test_eggplant_skin_raises_the_peak_force():
    egg = frictionless("eggplant")
    depth, push = peak_push(egg)
    _, push_no_skin = peak_push(egg.with_changes(skin=None))
    assert push.max() > 1.8 * push_no_skin.max()
    # the skin peak comes when the edge breaks in, in the first tenth of the depth
    assert depth[np.argmax(push[depth < 0.5])] < 0.1


def test_carrot_core_raises_the_mid_cut_force():
    carrot = frictionless("carrot")
    depth, push = peak_push(carrot)
    _, push_no_core = peak_push(carrot.with_changes(core=None))
    mid = (depth > 0.4) & (depth < 0.6)
    ratio = push[mid].mean() / push_no_core[mid].mean()
    assert ratio == pytest.approx(carrot.core.toughness_J_m2 / carrot.toughness_J_m2, rel=0.35)
    assert ratio > 1.4
    near_top = (depth > 0.1) & (depth < 0.2)  # outside the core: the same tissue
    assert push[near_top].mean() == pytest.approx(push_no_core[near_top].mean(), rel=0.05)


def test_yawed_blade_is_turned_back_into_the_cut_plane():
    model = CuttingModel(material("potato"))
    sec = model.material.shape.section(0.0)
    drive(model, sec.z_top_m + 0.002, sec.z_center_m, v_feed=0.03)
    r = model.step([0.0, 0.0, sec.z_center_m], R_ACROSS @ _rot_z(0.05), np.zeros(3), np.zeros(3), DT)
    assert r.torque_Nm[2] < 0.0  # yawed by +0.05 rad about z: restoring torque about -z
    r = model.step([0.002, 0.0, sec.z_center_m], R_ACROSS, np.zeros(3), np.zeros(3), DT)
    assert r.force_N[0] < 0.0  # pushed sideways by +2 mm: pushed back


def test_blade_above_or_beside_the_object_feels_nothing():
    model = CuttingModel(material("carrot"))
    r = model.step([0.0, 0.0, 0.2], R_ACROSS, [0, 0, -0.1], np.zeros(3), DT)
    assert not r.in_contact and not np.any(r.force_N)
    r = model.step([0.3, 0.0, 0.005], R_ACROSS, [0, 0, -0.1], np.zeros(3), DT)
    assert not r.in_contact and not model.cuts


def test_step_rejects_bad_input():
    model = CuttingModel(material("potato"))
    with pytest.raises(ValueError, match="dt_s"):
        model.step(np.zeros(3), R_ACROSS, np.zeros(3), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="NaN"):
        model.step([0.0, np.nan, 0.0], R_ACROSS, np.zeros(3), np.zeros(3), DT)


def test_skin_and_core_layers_of_toughness():
    mat = material("cucumber").with_changes(
        core=Core(toughness_J_m2=900.0, radius_fraction=0.3),
        skin=Skin(toughness_J_m2=500.0, thickness_m=0.002),
    )
    sec = TaperedCylinder(0.02, 0.02, 0.2).section(0.0)
    g = mat.toughness_at(sec, np.array([0.0, 0.0, 0.0, 0.0]), np.array([0.0399, 0.037, 0.03, 0.02]))
    assert list(g) == [500.0, mat.toughness_J_m2, mat.toughness_J_m2, 900.0]


@pytest.mark.parametrize("name", ["potato", "cucumber", "carrot", "eggplant"])
def test_reference_cut_work_matches_fracture_energy_with_layers(name):
    from sim.tasks.cutting.reference import reference_cut

    cut = reference_cut(material(name), slice_ratio=1.0, feed_m_s=0.03)
    assert cut.cut_through
    # skin and core included: toughness x area less the torn last ligament, up to the elastic energy
    assert cut.fracture_work_J == pytest.approx(cut.fracture_energy_J - cut.torn_energy_J, rel=0.03)
    assert cut.friction_work_J > 0.0
    assert cut.force_peak_N > cut.force_mean_N > 0.0


@pytest.mark.parametrize("name", ["potato", "cucumber", "carrot", "eggplant"])
def test_compiled_toughness_rule_is_the_materials_rule(name):
    from sim.tasks.cutting.strips import toughness_at

    mat = material(name)
    sec = mat.shape.section(0.0)
    ys = np.linspace(-sec.half_width_m, sec.half_width_m, 41)
    zs = np.linspace(sec.z_bottom_m, sec.z_top_m, 43)
    Y, Z = np.meshgrid(ys, zs)
    reference = mat.toughness_at(sec, Y, Z)
    skin, core = mat.skin, mat.core
    compiled = np.array([
        toughness_at(y, z, sec.half_width_m, sec.half_height_m, sec.z_center_m, mat.toughness_J_m2,
                     skin.toughness_J_m2 if skin else 0.0, skin.thickness_m if skin else 0.0,
                     core.toughness_J_m2 if core else 0.0, core.radius_fraction if core else 0.0)
        for y, z in zip(Y.ravel(), Z.ravel(), strict=True)
    ]).reshape(Y.shape)
    np.testing.assert_array_equal(compiled, reference)
    assert len(np.unique(reference)) == 1 + (skin is not None) + (core is not None)


def test_lengthwise_blade_is_flagged_not_silently_cutting():
    model = CuttingModel(material("cucumber"))
    along = np.column_stack([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # edge along the axis
    r = model.step([0.0, 0.0, 0.02], along, [0.0, 0.0, -0.01], np.zeros(3), DT)
    assert not r.in_contact and model.misaligned_steps == 1
    model.step([0.0, 0.0, 0.2], along, [0.0, 0.0, -0.01], np.zeros(3), DT)  # far above: not counted
    assert model.misaligned_steps == 1


def test_slice_force_is_applied_implicitly_against_the_blade_mass():
    """At a slow feed the slice force acts like a stiff damper along the edge (S / |v_t| = G_c w / v_n):
    with the blade's apparent mass it is the backward-Euler force S / (1 + c dt / m), which cannot
    reverse the edge motion within a step; a fast draw (c dt << m) keeps the full force."""
    mat = frictionless("carrot")
    sec = mat.shape.section(0.0)
    z = sec.z_center_m
    mass = 2.0
    for v_feed, v_slice in ((0.002, 0.004), (0.03, 0.2)):
        explicit, implicit = CuttingModel(mat), CuttingModel(mat)
        drive(explicit, sec.z_top_m + 0.002, z, v_feed=0.03)  # the same cut down to mid-height
        drive(implicit, sec.z_top_m + 0.002, z, v_feed=0.03)
        v = [0.0, v_slice, -v_feed]
        full = explicit.step([0.0, 0.0, z - 1e-4], R_ACROSS, v, np.zeros(3), DT)
        damped = implicit.step([0.0, 0.0, z - 1e-4], R_ACROSS, v, np.zeros(3), DT, edge_mass_kg=mass)
        assert full.slice_N > 0.0
        c = full.slice_N / v_slice
        assert damped.slice_N == pytest.approx(full.slice_N / (1.0 + c * DT / mass), rel=1e-9)
        assert damped.slice_N * DT / mass <= v_slice  # never more than stops the edge in one step
        assert damped.force_N[1] == pytest.approx(full.force_N[1] + full.slice_N - damped.slice_N, abs=1e-9)
        assert damped.push_N == pytest.approx(full.push_N, rel=1e-12)
        if v_slice > 0.1:
            assert damped.slice_N == pytest.approx(full.slice_N, rel=0.05)


def test_step_outputs_equal_their_definitions_under_random_motion():
    """The compiled step's derived outputs: `cut_through` is set exactly in the steps that fracture
    with every strip of the cut then through, and `slice_ratio` is xi at the edge site,
    min(|v_y| / max(-v_z, v_min), xi_max); `advance_wrench` returns the step's wrench."""
    rng = np.random.default_rng(11)
    model = CuttingModel(material("cucumber"))
    sec = model.material.shape.section(0.0)
    p = np.array([0.0, 0.0, sec.z_top_m + 0.002])
    through_steps = fracturing_steps = 0
    for i in range(6000):
        v = rng.normal(0.0, [0.001, 0.01, 0.02])
        v[1] += 0.05 * math.cos(2.0 * math.pi * i * DT)  # sawing to and fro
        v[2] -= 0.01
        step = model.step(p, R_ACROSS, v, np.zeros(3), DT, edge_mass_kg=1.5)
        out = model._out
        if step.in_contact:
            feed_min, xi_max = model.numerics.feed_speed_min_m_s, model.numerics.slice_ratio_max
            assert step.slice_ratio == min(abs(v[1]) / max(-v[2], feed_min), xi_max)
            np.testing.assert_array_equal(np.concatenate([step.force_N, step.torque_Nm]), out[:6])
        if step.fracturing_length_m > 0.0:
            fracturing_steps += 1
            through = all(c.cut_through for c in model.cuts)
            assert (out[22] > 0.0) == through
            through_steps += through
        p = p + v * DT
        p[2] = max(p[2], 0.0)
    assert fracturing_steps > 100 and through_steps >= 1
    assert model.cut_through
