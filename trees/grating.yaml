# Grating (paper 003), generated from demonstrations by `hybridtree segment`: locate the
# grater and the bowl from their markers, then the finite-state machine of the segmented
# states (reach the grater, grate pass after pass, reach the bowl) and release the remains.
# Edit freely: the pass count, the force band, a state's stiffness (`hybridtree validate`).
# Run:  hybridtree run trees/grating.yaml --object carrot --seed 10
# Source: 19 demonstrations in skills/grating/demonstrations; 3 states found (segmentation points at aligned
# samples [0, 229, 2332, 2516]).
name: grating
scene: grating_table
tick_hz: 100
controller: {mode: amp}
params:
  # grating passes before carrying the remains to the bowl
  passes: 5
  # end condition: stop grating when the tool is this close to the blades (the vegetable used up)
  min_height_m: 0.03
  # force band: the learned normal force is clipped to [force_min_N, force_max_N]; a pass pressing less on
  # average ends grating
  force_min_N: 2.0
  # (keep it below the softest vegetable's break force)
  force_max_N: 25.0
root:
  sequence:
    children:
      - {locate: {name: locate_grater, marker: grater, out: grater}}
      - {locate: {name: locate_bowl, marker: bowl, out: bowl}}
      - {set: {key: grating, value: {passes: 0, height_m: 1.0, force_mean_N: 0.0}}}
      - monitor:
          abort_if: [vegetable_broken]
          child:
            fsm:
              name: grating
              initial: reach_grater
              states:
                # state 1: frame grater; variables of interest: x position, y position, z position; lambda
                # mean [0.52, 0.47, 0.55]; models: grating/reach_grater (coupled_ds: stable DS to the
                # attractor [-0.027, 0.028, 0.099] m in grater, orientation coupled)
                reach_grater:
                  do: {reach: {model: grating/reach_grater, frame: grater, variables: [position, position, position], stiffness_N_m: 800.0, demonstration: grating/00, samples: [0, 229]}}
                  transitions:
                    - {on: success, to: grate}    # attractor reached
                    - {on: failure, to: failed}
                # state 2: frame grater; variables of interest: x position, y position, z force; lambda mean
                # [0.53, 0.54, 0.44]; models: grating/grate_stroke (passes top -> bottom); grating/grate_force
                # (force GMR F = f(x) on z); grating/grate_lambda (lambda GMR)
                grate:
                  do: {grate: {model: grating/grate, frame: grater, variables: [position, position, force], stiffness_N_m: 1500.0, force_min_N: params.force_min_N, force_max_N: params.force_max_N, demonstration: grating/00, samples: [229, 2332]}}
                  transitions:
                    - {on: success, if: {compare: {key: grating.passes, op: '>=', value: params.passes}}, to: reach_bowl}
                    - {on: success, if: {compare: {key: grating.height_m, op: <=, value: params.min_height_m}}, to: reach_bowl}
                    - {on: success, if: {compare: {key: grating.force_mean_N, op: <, value: params.force_min_N}}, to: reach_bowl}
                    - {on: success, to: grate}
                    - {on: failure, to: failed}
                # state 3: frame bowl; variables of interest: x position, y position, z position; lambda mean
                # [0.49, 0.58, 0.5]; models: grating/reach_bowl (coupled_ds: stable DS to the attractor
                # [0.005, 0.003, 0.125] m in bowl, orientation coupled)
                reach_bowl:
                  do: {reach: {model: grating/reach_bowl, frame: bowl, variables: [position, position, position], stiffness_N_m: 800.0, demonstration: grating/00, samples: [2332, 2516]}}
                  transitions:
                    - {on: success, to: release}    # attractor reached
                    - {on: failure, to: failed}
                release:
                  do: {release: {}}
                  transitions:
                    - {on: success, to: done}
                    - {on: failure, to: failed}
                done: {final: success}
                failed: {final: failure}
