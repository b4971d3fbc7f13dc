scene: cutting_board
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
T_tool_marker:
  translation_m:
  - 0.021612940085377227
  - -4.7225947163223486e-05
  - -0.08992149562978843
  rotation_wxyz:
  - 0.4999016928315224
  - -0.5000859437079193
  - 0.499800448441533
  - -0.5002118132827137
extra:
  marker:
    dictionary: DICT_4X4_50
    id: 7
    side_m: 0.06
  check_against_simulator:
    position_error_mm: 0.2816211708647162
    rotation_error_deg: 0.014757819392206885
