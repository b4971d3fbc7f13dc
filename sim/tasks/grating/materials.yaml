# Grating materials of the vegetables (read by sim/tasks/grating/materials.py). SI units.
#
# youngs_modulus_Pa: the flesh's elastic modulus in compression. Raw carrot root tissue is stiff
#   (about 5-10 MPa), zucchini and cucumber flesh softer (about 2-4 MPa); typical of the ranges
#   reported for fruit and vegetable parenchyma (N. N. Mohsenin, "Physical properties of plant and
#   animal materials", 1986; J. F. V. Vincent, Advances in Botanical Research 17, 1990). The normal
#   contact stiffness of the vegetable's flat end on the grater is that of a flat circular punch of
#   radius a on an elastic body, k = 2 a E / (1 - nu^2) (K. L. Johnson, "Contact mechanics", 1985,
#   section 3.8), with nu = poisson_ratio (turgid tissue, 0.3-0.45).
# bite_force_N: below this normal force the blade edges ride over the flesh without cutting into it
#   (the lower end of the grating band). One feels it when grating: a light touch does nothing.
# break_force_N: the normal force at which the vegetable, held 5 cm from its end, snaps or crushes
#   (the upper end of the band; the run fails). Bending a 2 cm rod with a 5 cm lever to its
#   flexural strength (carrot about 2 MPa, cucumber/zucchini well below 1 MPa) gives a few tens of
#   newtons for carrot, half that for the soft ones; the values are of that order.
# shortening_per_pass_m: Archard-like removal, dV = k_w F_n ds while the blades bite. k_w is set so a
#   pass over the whole blade rows at the band's middle force (the geometric mean of bite and
#   break force) shortens the vegetable by this amount: about 2 mm, what paper 003 observed per
#   pass (section V-e). Softer flesh has a lower band, so the same shortening needs less force.
# blade_kinetic_coefficient / blade_catch_coefficient: the blades' resistance to the pass, as a
#   ratio of the normal force, while cutting (kinetic) and to start moving again once caught on a
#   blade edge (catch, higher: the edge must first shear the flesh in front of it). Tangential to
#   normal force ratios of about 0.5-1 are typical of abrasive cutting of soft solids (A. G. Atkins,
#   "The science and engineering of cutting", 2009, chapter on grating/abrasion).
# plate_friction_coefficient: wet flesh on the smooth steel outside the blade rows (0.2-0.3).
# density_kg_m3: as for cutting (sim/tasks/cutting/materials.yaml); zucchini like cucumber.

carrot:
  youngs_modulus_Pa: 7.0e+6
  poisson_ratio: 0.35
  bite_force_N: 4.0
  break_force_N: 40.0
  shortening_per_pass_m: 0.002
  blade_kinetic_coefficient: 0.6
  blade_catch_coefficient: 1.1
  plate_friction_coefficient: 0.25
  density_kg_m3: 1030.0

cucumber:
  youngs_modulus_Pa: 2.0e+6
  poisson_ratio: 0.4
  bite_force_N: 2.5
  break_force_N: 20.0
  shortening_per_pass_m: 0.002
  blade_kinetic_coefficient: 0.5
  blade_catch_coefficient: 0.9
  plate_friction_coefficient: 0.2
  density_kg_m3: 960.0

zucchini:
  youngs_modulus_Pa: 3.0e+6
  poisson_ratio: 0.4
  bite_force_N: 3.0
  break_force_N: 24.0
  shortening_per_pass_m: 0.002
  blade_kinetic_coefficient: 0.55
  blade_catch_coefficient: 1.0
  plate_friction_coefficient: 0.2
  density_kg_m3: 950.0
