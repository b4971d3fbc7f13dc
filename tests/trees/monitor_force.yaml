# A condition monitor aborts the cut when the estimated contact force exceeds the object's limit.
name: monitor_force
params: {force_limit_N: 60}
root:
  sequence:
    - monitor:
        name: guarded_cut
        abort_if:
          - force_above: params.force_limit_N
          - left_workspace: {min: [0.2, -0.4, 0.0], max: [0.8, 0.4, 0.6]}
        child:
          fake_cut: {ticks: 100}
    - succeed: {name: after}
