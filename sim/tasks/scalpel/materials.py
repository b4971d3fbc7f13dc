"""Sheet materials of the scalpel task: cork, PVC and penoplex (paper 002's three sheets).

The paper names the materials only. The parameters below are stated assumptions, each derived from
handbook values of the material class; the cutting toughness is the quantity that matters:

- cutting_toughness_J_m2 (G_c): energy per unit area of new cut surface. For a brittle-ish solid
  G_c ~ K_IC^2 / E. Agglomerated cork: K_IC ~ 0.15 MPa m^0.5, E ~ 15 MPa (Gibson & Ashby, Cellular
  Solids, cork data) -> ~1.5 kJ/m^2. Rigid PVC foam board (density ~0.5 g/cm^3): K_IC ~ 0.7 MPa m^0.5,
  E ~ 0.18 GPa -> ~3 kJ/m^2 (solid PVC is higher still; a scalpel cuts the foamed board). Penoplex
  (extruded polystyrene foam, ~30 kg/m^3): K_IC ~ 0.07 MPa m^0.5, E ~ 17 MPa -> ~0.3 kJ/m^2.
- friction: Coulomb coefficient of the steel blade on the material (cork grips, foams slide).
- flank_pressure_Pa: pressure the cut faces exert on the blade's flanks (elastic closure of the
  kerf); drag = friction * pressure * wetted flank area.
- thickness_m, target_depth_m: the sheet and the cut the task asks for.

PVC is the hardest sheet to cut (largest G_c), penoplex the easiest.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SheetMaterial:
    name: str
    cutting_toughness_J_m2: float
    friction: float
    flank_pressure_Pa: float
    thickness_m: float
    target_depth_m: float
    colour_rgba: tuple[float, float, float, float]
    doc: str = ""


MATERIALS: dict[str, SheetMaterial] = {
    "cork": SheetMaterial("cork", 1500.0, 0.6, 40e3, 0.006, 0.003, (0.72, 0.52, 0.33, 1.0),
                          "agglomerated cork sheet, 6 mm"),
    "pvc": SheetMaterial("pvc", 3000.0, 0.4, 60e3, 0.004, 0.002, (0.92, 0.92, 0.95, 1.0),
                         "rigid PVC foam board, 4 mm"),
    "penoplex": SheetMaterial("penoplex", 300.0, 0.3, 10e3, 0.020, 0.010, (0.95, 0.6, 0.2, 1.0),
                              "extruded polystyrene foam (penoplex), 20 mm"),
}
"""The sheets by name (the run object, `--object NAME`)."""


def sheet_material(name: str) -> SheetMaterial:
    if name not in MATERIALS:
        raise ValueError(f"unknown sheet material {name!r}; known: {', '.join(MATERIALS)}")
    return MATERIALS[name]
