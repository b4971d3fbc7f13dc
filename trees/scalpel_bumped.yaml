# The tank ablation of paper 002's scalpel cut: trees/scalpel.yaml in the scene scalpel_sheet_bumped,
# where a person bumps the arm sideways near the end of the cut (5 N along +y for 0.3 s once the
# TCP reaches x = 0.48 m, 70 of the 80 mm). Under qp the tank holds the stiffness back when the law
# returns to holding position at a large error; under qp_notank its bookkeeping goes below epsilon.
# Run:  hybridtree compare trees/scalpel_bumped.yaml --objects cork,pvc,penoplex --modes qp,qp_notank
name: scalpel_bumped
scene: scalpel_sheet_bumped
tick_hz: 100
max_time_s: 60
controller: {mode: qp}
params: {material: cork, depth_m: 0.003, force_limit_N: 60}
blackboard:
  entry: [0.41, 0.0, 0.006]          # entry point on the sheet surface (the object file sets its height)
  above_entry: [0.41, 0.0, 0.05]
  above_end: [0.49, 0.0, 0.05]
root:
  sequence:
    - approach: {name: above_entry, to: above_entry, orientation: [0.0, 1.0, 0.0, 0.0], stiffness_N_m: 2000.0}
    - approach: {name: to_surface, to: entry, speed_m_s: 0.02, stiffness_N_m: 2000.0, tolerance_m: 0.002}
    - monitor:
        abort_if: [{force_above: params.force_limit_N}]
        child: {scalpel_cut: {material: {ref: params.material}, entry: entry, depth_m: params.depth_m}}
    - approach: {name: lift, to: above_end, speed_m_s: 0.05, stiffness_N_m: 2000.0}
