scene: grating_table
T_robot_camera:
  translation_m:
  - 1.1502328776664583
  - 2.2309606395591614e-05
  - 0.7498432174824587
  rotation_wxyz:
  - 0.28270110746628097
  - -0.648141278776095
  - -0.6481112364468085
  - 0.28274510035580763
intrinsics:
  width_px: 640
  height_px: 480
  fx_px: 615.0
  fy_px: 615.0
  cx_px: 319.5
  cy_px: 239.5
residual_rms_mm: 0.4164685083995958
residual_max_mm: 0.978276809525887
reprojection_rms_px: 0.3194758318695468
n_views: 18
extra:
  note: the camera is mounted as in the cutting_board scene; this is that calibration
    (T_robot_camera and intrinsics)

