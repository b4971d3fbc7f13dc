name: layup_collaboration
doc: The layup_plate scene with an on-site person who pushes the tool with 10 N along base x from t = 2.5 s for 1.5 s.
robot:
  tool: roller
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
wrench_sensor: {force_noise_N: 0.1, torque_noise_Nm: 0.005}
camera: null
objects:
  - {type: table, name: table, center_xy_m: [0.35, 0.0], size_m: [1.3, 1.4, 0.04], top_z_m: 0.0}
  - {type: plate, name: plate, key: plate}
  - {type: onsite_person, name: onsite_person, start_s: 2.5, duration_s: 1.5, force_N: [10.0, 0.0, 0.0], ramp_s: 0.1}
