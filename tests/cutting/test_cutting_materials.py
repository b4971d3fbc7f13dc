"""Loading and validation of the cutting materials (sim/tasks/cutting/materials.yaml)."""

from __future__ import annotations

import pytest
import yaml

from sim.tasks.cutting.materials import load_materials, material, material_names
from sim.tasks.cutting.shapes import Ellipsoid, TaperedCylinder


def test_packaged_materials_have_the_four_vegetables_with_their_layers():
    assert set(material_names()) == {"potato", "cucumber", "carrot", "eggplant"}
    egg, carrot = material("eggplant"), material("carrot")
    assert egg.skin is not None and egg.skin.toughness_J_m2 > 5 * egg.toughness_J_m2
    assert carrot.core is not None and carrot.core.toughness_J_m2 > carrot.toughness_J_m2
    assert isinstance(material("potato").shape, Ellipsoid)
    assert isinstance(carrot.shape, TaperedCylinder)
    for name in material_names():
        m = material(name)
        assert 0.0 <= m.friction_coefficient < 1.0
        assert 500.0 < m.density_kg_m3 < 1200.0
        assert 0.0 < m.shape.height_m < 0.1


def test_every_value_in_the_yaml_carries_a_comment():
    from sim.tasks.cutting.materials import MATERIALS_PATH

    lines = MATERIALS_PATH.read_text(encoding="utf-8").splitlines()
    scalar_lines = [ln for ln in lines if ":" in ln and not ln.strip().startswith("#")
                    and ln.split(":", 1)[1].split("#")[0].strip() and "kind:" not in ln]
    uncommented = [ln for ln in scalar_lines if "#" not in ln]
    assert uncommented == []


def test_unknown_vegetable_lists_the_known_ones():
    with pytest.raises(ValueError, match="known materials: potato"):
        material("zucchini")


@pytest.mark.parametrize(
    "change,message",
    [
        ({"toughness_J_m2": -1.0}, r"toughness_J_m2: must be > 0"),
        ({"toughness_J_m2": "hard"}, r"expected a number"),
        ({"colour": "red"}, r"unknown keys \['colour'\]"),
        ({"shape": {"kind": "cube", "side_m": 0.1}}, r"unknown shape kind 'cube'"),
        ({"shape": {"kind": "cylinder", "radius_m": 0.02}}, r"needs exactly \['length_m', 'radius_m'\]"),
        ({"core": {"toughness_J_m2": 500.0, "radius_fraction": 1.5}}, r"radius_fraction: must be in \(0, 1"),
    ],
)
def test_bad_material_files_name_the_file_the_material_and_the_key(tmp_path, change, message):
    spec = {
        "toughness_J_m2": 100.0, "friction_coefficient": 0.3, "face_pressure_Pa": 1000.0,
        "lateral_stiffness_N_m3": 1.0e7, "density_kg_m3": 1000.0,
        "shape": {"kind": "cylinder", "radius_m": 0.02, "length_m": 0.1},
    }
    spec.update(change)
    path = tmp_path / "veg.yaml"
    path.write_text(yaml.safe_dump({"gourd": spec}), encoding="utf-8")
    with pytest.raises(ValueError, match=message) as info:
        load_materials(path)
    assert "veg.yaml:gourd" in str(info.value)
