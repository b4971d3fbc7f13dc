# Material variants: an object that looks like its base vegetable (same shape and colour, so the
# camera classifies it as the base) but cuts differently. `changes` override the base's parameters
# in materials.yaml (mappings such as skin or core are merged key by key). A run selects one with
# `--object NAME` (trees/objects/NAME.yaml); the scene places the base vegetable with this material.

carrot_woody:
  base: carrot
  # An old, woody carrot. Its lignified core (xylem) is several times tougher than fresh core tissue
  # and fills more of the section: woody plant tissue reaches 10^3-10^4 J/m^2 (Vincent, "Fracture
  # properties of plants") against 750 J/m^2 for the fresh core. Dry, fibrous flesh grips the blade
  # faces hard (20 kPa against 2.5 kPa), so the blade's in-plane motion, the sawing strokes included,
  # meets ten times the friction. The lignified fibres are not severed by the edge sliding along them
  # but must be crushed through: the slicing motion lowers the press force little (effective slice
  # ratio capped at 0.3, so a stroke saves at most 1 - 1/(1 + 0.3^2) = 8 % of the press force, against
  # up to 99 % in fresh flesh). The saw's learned vertical stiffness (~800 N/m) cannot press the
  # ~50 N the core needs; a stiff vertical press (chop, 2500 N/m) gets through.
  changes:
    slice_ratio_max: 0.3
    face_pressure_Pa: 20000.0
    core: {toughness_J_m2: 3000.0, radius_fraction: 0.6}
