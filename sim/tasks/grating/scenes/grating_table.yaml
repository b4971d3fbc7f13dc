name: grating_table
doc: Panda with a gripper holding the vegetable, a box grater and a bowl with ArUco markers (layout from the seed), a fixed RGB-D camera.
robot:
  tool: gripper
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
  - {type: grating_station, name: station}
