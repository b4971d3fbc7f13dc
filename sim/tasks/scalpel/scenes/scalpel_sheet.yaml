name: scalpel_sheet
doc: Panda with a scalpel over a sheet (cork, PVC or penoplex, the run object) on the table, no camera.
robot:
  tool: scalpel
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
wrench_sensor: {force_noise_N: 0.1, torque_noise_Nm: 0.005}
camera: null
objects:
  - {type: table, name: table, center_xy_m: [0.35, 0.0], size_m: [1.3, 1.4, 0.04], top_z_m: 0.0}
  - {type: scalpel_sheet, name: sheet, cut_start_xy_m: [0.41, 0.0], cut_length_m: 0.08}
