# A monitor ends its child successfully when a condition on the blackboard holds (e.g. cut through).
name: monitor_succeed
inputs: [cut]
root:
  monitor:
    name: cut_until_through
    succeed_if:
      - compare: {key: cut.depth_m, op: '>=', value: 0.03}
      - equals: {key: cut.through, value: true}
    child:
      fake_cut: {ticks: 1000}
