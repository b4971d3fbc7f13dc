# A finite-state machine as automatic segmentation writes it: each state runs one skill leaf;
# transitions fire on the skill's result or on conditions.
name: fsm_walk
inputs: [grater]
root:
  fsm:
    name: grate
    initial: reach
    states:
      reach:
        do: {fake_move: {to: grater.start, duration_s: 0.02}}
        transitions:
          - {on: success, to: press}
          - {on: failure, to: aborted}
      press:
        do: {fake_cut: {ticks: 100}}
        transitions:
          - {if: {force_above: 15}, to: pass}
          - {on: failure, to: aborted}
      pass:
        do: {fake_cut: {ticks: 2}}
        transitions:
          - {on: success, if: {compare: {key: grater.passes, op: '>=', value: 2}}, to: done}
          - {on: success, to: reach}
      done: {final: success}
      aborted: {final: failure}
