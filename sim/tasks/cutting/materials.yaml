# Cutting materials and shapes of the vegetables (read by sim/tasks/cutting/materials.py).
#
# Units: SI throughout (J/m^2, m, Pa, N/m^3, kg/m^3). Each value says where it comes from.
#
# Toughness G_c is the work of fracture per unit area of new cut surface (the cut area, not the two
# faces, as in Atkins' cutting analyses). Work-of-fracture values reported for fleshy plant tissue
# (parenchyma of tubers, fruits and roots, from wedge, blade and notched-beam tests) are of the order
# of 10^2 J/m^2: tens to several hundred J/m^2 (see the review by J. F. V. Vincent, "Fracture
# properties of plants", Advances in Botanical Research 17, 1990, and A. G. Atkins, "The science and
# engineering of cutting", 2009, for cutting of soft solids). The values below are chosen in that
# range from the tissue's structure (turgid and dense vs spongy and air-filled, fibrous vs not) and
# then checked against the force one feels: pressing a 6 cm wide potato takes about 15-20 N with a
# kitchen knife. They are model parameters, not measurements of a particular sample.
#
# Friction: a steel blade on wet plant tissue is lubricated by cell sap; kinetic coefficients of
# about 0.2 - 0.5 are typical of wet-tissue-on-steel sliding. face_pressure_Pa is the normal
# pressure the two cut halves exert on the blade faces (the blade wedges the halves apart by its
# thickness, about 1-2 mm, and the elastic tissue pushes back); it is set so that a fully embedded
# kitchen blade feels a few newtons of drag, as one feels when a knife "sticks" in a potato.
# lateral_stiffness_N_m3: resistance of the cut walls to moving the blade out of its cut plane, per
# unit embedded face area and unit sideways offset. Elastic bending of the halves alone would give the
# tissue's Young's modulus (1-10 MPa) over the depth that bends (a few cm), ~1e8 N/m^3; but the walls
# give way (the tissue crushes locally at the edge and the cut widens), so the effective restraint is
# far lower: set so that a fully embedded blade pushed 1 mm sideways feels a few newtons.
#
# Shapes: the object frame has its origin on the board surface under the centre of the object,
# x along the object's long axis, z up; every cross-section across x is an ellipse resting on or
# above the board. Sizes are those of typical supermarket produce; keep them aligned with the
# vegetable models of the scenes (sim/tasks/cutting/vegetables.py).

potato:
  # Dense, turgid, uniform starch parenchyma: the reference "homogeneous" material.
  toughness_J_m2: 250.0          # mid-range of tuber parenchyma work of fracture (0.1-0.4 kJ/m^2)
  friction_coefficient: 0.30     # starch-rich sap makes a sticky but lubricated contact
  face_pressure_Pa: 2000.0       # a potato grips the blade noticeably (dense, stiff flesh, E ~ 3-5 MPa)
  lateral_stiffness_N_m3: 3.0e+6  # stiff flesh; see header
  density_kg_m3: 1080.0          # potatoes sink in water; 1.06-1.10 g/cm^3 is the usual range
  shape:
    kind: ellipsoid
    semi_axes_m: [0.045, 0.032, 0.028]   # 9 x 6.4 x 5.6 cm tuber lying on its flat side

cucumber:
  # Watery, brittle flesh with a thin waxy skin that barely matters.
  toughness_J_m2: 150.0          # brittle, low-toughness fruit flesh (lower half of the range)
  skin:
    toughness_J_m2: 300.0        # thin cuticle, about twice the flesh
    thickness_m: 0.001           # ~1 mm rind
  friction_coefficient: 0.20     # very wet surface, low friction
  face_pressure_Pa: 1200.0       # soft flesh (E ~ 1-2 MPa) presses lightly on the blade
  lateral_stiffness_N_m3: 2.0e+6  # softer flesh than potato
  density_kg_m3: 960.0           # ~95 % water with some gas space; floats just below the surface
  shape:
    kind: cylinder
    radius_m: 0.020              # 4 cm diameter
    length_m: 0.20               # 20 cm long

carrot:
  # Hard root with a marked radial structure: outer cortex (phloem) around a denser vascular core
  # (xylem); the core takes the most force to cut through.
  toughness_J_m2: 400.0          # hard, fibrous root tissue: upper part of the parenchyma range
  core:
    toughness_J_m2: 750.0        # denser, fibre-rich vascular core, taken ~2x the cortex
    radius_fraction: 0.5         # the core spans about half the root's radius
  friction_coefficient: 0.35     # firm tissue, less sap than potato
  face_pressure_Pa: 2500.0       # stiffest flesh of the four (E ~ 5-10 MPa)
  lateral_stiffness_N_m3: 4.0e+6  # stiffest flesh of the four
  density_kg_m3: 1030.0          # carrots sink slowly; ~1.0-1.05 g/cm^3
  shape:
    kind: tapered_cylinder
    radius_start_m: 0.016        # crown end (x = -length/2)
    radius_end_m: 0.008          # tip end (x = +length/2)
    length_m: 0.18               # 18 cm long

eggplant:
  # Tough, leathery skin around a soft, spongy, air-filled flesh: the skin dominates the force peaks
  # (when the edge first breaks in and again at the bottom).
  toughness_J_m2: 80.0           # spongy aerenchyma-like flesh: low end of the range
  skin:
    toughness_J_m2: 1500.0       # leathery epidermis; resists initiation like a thin sheet of polymer
    thickness_m: 0.0015          # 1-2 mm skin
  friction_coefficient: 0.40     # the spongy flesh grips the blade faces
  face_pressure_Pa: 800.0        # soft, compressible flesh (E < 1 MPa) presses only lightly
  lateral_stiffness_N_m3: 1.0e+6  # soft, spongy flesh
  density_kg_m3: 600.0           # eggplants float high: much of the flesh volume is air
  shape:
    kind: tapered_cylinder
    radius_start_m: 0.038        # blossom (thick) end
    radius_end_m: 0.026          # stem end
    length_m: 0.20               # 20 cm long
