# Paper 002: a straight scalpel cut in a sheet, played from the GMR behaviour prior under the
# QP-tuned impedance (mode qp). Baselines: --mode constant (500 N/m), --mode kmax (5000 N/m).
# Run:  hybridtree run trees/scalpel.yaml --object pvc
#       hybridtree compare trees/scalpel.yaml --objects cork,pvc,penoplex --modes qp,constant,kmax
name: scalpel
scene: scalpel_sheet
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
