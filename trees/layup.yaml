name: layup
scene: layup_plate
tick_hz: 100
max_time_s: 200
controller: {mode: cartesian}
inputs: [plate]
params: {force_limit_N: 60, coverage_min: 0.98}
blackboard: {cell: {min: [0.2, -0.4, 0.1], max: [0.8, 0.4, 0.7]}}
root:
  sequence:
    - condition: {name: reachable, check: {plate_reachable: {plate: plate}}}
    - monitor:
        name: watch
        abort_if: [{force_above: params.force_limit_N}, {left_workspace: cell}]
        child: {layup: {plate: plate, out: layup}}
    - condition: {name: covered, check: {compare: {key: layup.coverage_estimate, op: '>=', value: params.coverage_min}}}
