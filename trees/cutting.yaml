# Robotic cutting (paper 000): detect the vegetable, pick slicing or sawing by its class, cut inside
# condition monitors until the knife is through, lift the knife. Each cut starts where the
# demonstrators started: about 11 cm before the cutting point along the blade and 13 cm above it.
# Run:  hybridtree run trees/cutting.yaml --object carrot --out runs/cutting-carrot
# Without --object the vegetable (and its pose) is drawn from --seed.
name: cutting
scene: cutting_vegetable
tick_hz: 100
max_time_s: 60
# aic with law joint: the learned stiffness profile mapped to joint space (Eq. 22-24, as --mode joint_vs);
# --mode hic / lic replace it by the constants below through the same law (baselines; lic: the
# lowest stiffness the learned profiles command, 196.7 N/m, rounded down: docs/cutting.md);
# --mode cartesian runs the learned profile through the Cartesian law instead.
# damping_ratio 2 (every mode alike): an overdamped arm, as a braced human arm is while cutting, so
# that the knife does not accelerate into the board when the material gives way at breakthrough
controller: {mode: aic, law: joint, damping_ratio: 2.0, hic: {stiffness_N_m: 3000.0}, lic: {stiffness_N_m: 195.0}}
blackboard:
  workspace: {min: [0.2, -0.35, 0.0], max: [0.8, 0.35, 0.5]}
params:
  force_limit_N: 80.0          # abort a strategy above this estimated tool force
  torque_limit_Nm: 10.0        # ... or above this estimated tool torque
# One guarded cut, used by every strategy: approach above the cut, then cut with the given skill inside
# condition monitors (force, torque, workspace) until the knife is through.
subtrees:
  guarded_cut:
    args:
      cut: {type: node, doc: the cutting skill leaf}
    root:
      monitor:
        abort_if:
          - {force_above: params.force_limit_N}
          - {torque_above: params.torque_limit_Nm}
          - {left_workspace: workspace}
        succeed_if: [cut_through]
        child:
          sequence:
            - approach: {name: above_cut, to: target.cut_point, offset: [-0.11, 0.0, 0.13],
                         offset_along: target.cutting_direction, orientation: target.cut_quat_wxyz}
            - $cut
root:
  sequence:
    name: cutting
    children:
      - detect: {target: any, out: target}
      - strategy_selector:
          name: cut
          decide:
            on: target.class
            cases:
              potato: [slice, saw, chop]
              cucumber: [slice, saw, chop]
              carrot: [saw, chop, slice]
              eggplant: [saw, chop, slice]
            default: [saw, chop]
          strategies:
            slice: {use: {tree: guarded_cut, args: {cut: {slice: {target: target}}}}}
            saw: {use: {tree: guarded_cut, args: {cut: {saw: {target: target}}}}}
            chop: {use: {tree: guarded_cut, args: {cut: {chop: {target: target}}}}}
      - approach: {name: lift, to: target.cut_point, offset: [0.0, 0.0, 0.06]}
