name: press
scene: toy_pad
max_time_s: 5
controller: {mode: cartesian}
root:
  monitor:
    abort_if: [{force_above: 60}]
    succeed_if: [{toy_pressed: 5}]
    child: {toy_press: {travel_m: 0.06}}
