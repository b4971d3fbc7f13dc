name: cutting_vegetable
doc: The cutting_board scene with one vegetable on the board (the run's object, else drawn from the seed) at a seeded pose within +-5 cm of the board centre and yaw in [-90, 90] deg; calibration marker on the tool.
robot:
  tool: knife
  q0: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
wrench_sensor: {force_noise_N: 0.1, torque_noise_Nm: 0.005}
camera:
  name: scene_camera
  pos_m: [1.15, 0.0, 0.75]
  look_at_m: [0.45, 0.0, 0.1]
  width_px: 640
  height_px: 480
  fx_px: 615.0
  fy_px: 615.0
objects:
  - {type: table, name: table, center_xy_m: [0.35, 0.0], size_m: [1.3, 1.4, 0.04], top_z_m: 0.0}
  - {type: board, name: board, pos_m: [0.5, 0.0, 0.0], size_m: [0.4, 0.3, 0.02]}
  - {type: tool_marker, name: tool_marker}
  - {type: vegetable, name: vegetable, max_offset_m: 0.05, yaw_range_deg: [-90, 90]}
