# expect: 11:24 controller.hic.stiffness_N_m must be a number > 0 and <= 10000, got -5 (hint: e.g. stiffness_N_m: 3000.0 (the default))
# expect: 12:18 controller.damping_ratio must be a number >= 0.1 and <= 5 or null, got 'high'
# expect: 13:8 controller.law must be one of cartesian, hybrid, joint, got 'jiont' (hint: did you mean 'joint'?)
# expect: 16:27 controller.joint.stiffness_max_Nm_rad must exceed stiffness_min_Nm_rad (20.0), got 10.0
# expect: 17:3 unknown controller setting 'nullspace_frequency_rad_s' (hint: nullspace_frequency_rad_s is a setting of cartesian, hybrid, joint, position
# Every bad controller setting is reported at its own value (nested mappings too), not at the mapping.
name: controller_settings
controller:
  mode: hic
  lic: {stiffness_N_m: 150.0}
  hic: {stiffness_N_m: -5}
  damping_ratio: high
  law: jiont
  joint:
    stiffness_min_Nm_rad: 20.0
    stiffness_max_Nm_rad: 10.0
  nullspace_frequency_rad_s: 4.0
root: succeed
