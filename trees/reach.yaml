# The first runnable tree: the knife visits a few poses over the cutting board and comes back.
# Run:  hybridtree run trees/reach.yaml --out runs/reach
name: reach
scene: cutting_board
tick_hz: 100
max_time_s: 40
controller: {mode: cartesian}
root:
  sequence:
    name: reach_over_board
    children:
      - approach: {name: above_board, to: [0.5, 0.0, 0.25], orientation: [0.0, 1.0, 0.0, 0.0]}
      - approach: {name: left_front, to: [0.62, 0.1, 0.12]}
      - approach: {name: right_front, to: [0.62, -0.1, 0.12]}
      - approach: {name: right_back, to: [0.4, -0.1, 0.12], orientation: [0.0, 0.9239, 0.3827, 0.0]}
      - approach: {name: left_back, to: [0.4, 0.1, 0.12], orientation: [0.0, 1.0, 0.0, 0.0]}
      - approach: {name: home, to: [0.5, 0.0, 0.3], stiffness_N_m: 2000.0}
