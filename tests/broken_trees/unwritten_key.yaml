# expect: 7:24 blackboard key 'target.width_m' is read here but no node writes it
name: unwritten_key
root:
  sequence:
    - fake_detect: {out: detection}
    - condition:
        compare: {key: target.width_m, op: '>', value: 0.02}
