name: scalpel_sheet_bumped
doc: "The scalpel_sheet scene with a person who bumps the arm sideways near the end of the cut: when the TCP reaches x = 0.48 m (70 of the 80 mm cut), a push of 5 N on the tool along base +y for 0.3 s (0.1 s ramps). The tank ablation's scenario (docs/scalpel.md)."
robot:
  tool: scalpel
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
wrench_sensor: {force_noise_N: 0.1, torque_noise_Nm: 0.005}
camera: null
objects:
  - {type: table, name: table, center_xy_m: [0.35, 0.0], size_m: [1.3, 1.4, 0.04], top_z_m: 0.0}
  - {type: scalpel_sheet, name: sheet, cut_start_xy_m: [0.41, 0.0], cut_length_m: 0.08}
  - {type: onsite_person, name: onsite_person, start_s: 0.0, start_x_m: 0.48, duration_s: 0.3, force_N: [0.0, 5.0, 0.0], ramp_s: 0.1}
