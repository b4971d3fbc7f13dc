name: layup_plate
doc: Panda with the layup roller over a plate on a pedestal (the run's object file gives its four vertices), no camera.
robot:
  tool: roller
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
wrench_sensor: {force_noise_N: 0.1, torque_noise_Nm: 0.005}
camera: null
objects:
  - {type: table, name: table, center_xy_m: [0.35, 0.0], size_m: [1.3, 1.4, 0.04], top_z_m: 0.0}
  - {type: plate, name: plate, key: plate}
