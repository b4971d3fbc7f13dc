name: layup_collaboration
scene: layup_collaboration
tick_hz: 100
max_time_s: 10
controller: {mode: cartesian}
root:
  sequence:
    - approach: {to: [0.45, -0.04, 0.36], orientation: [0.0, 1.0, 0.0, 0.0], duration_s: 1.5}
    - collaborate: {free_axes: [x], duration_s: 5.5, out: collaboration}
