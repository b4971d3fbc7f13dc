# Every composite, decorator and leaf of the language in one tree, for tick-by-tick tests.
name: nodes
inputs: [door]
root:
  sequence:
    name: main
    children:
      - include: parts/approach_part.yaml
      - condition: {exists: approached}
      - selector:
          name: reactive_choice
          memory: false
          children:
            - guard:
                if: {equals: {key: door, value: open}}
                child: {fake_cut: {ticks: 3, model: cutting/saw}}
            - running: {name: wait_for_door}
      - parallel:
          name: together
          policy: selected
          selected: [lifter]
          children:
            - repeat: {times: 2, child: {fake_cut: {ticks: 1}}, name: lifter}
            - running: {name: background}
      - retry:
          attempts: 3
          child:
            inverter: {fake_cut: {ticks: 1, name: flaky}}
      - selector:
          name: memory_choice
          children: [fail, {sequence: {memory: true, children: [{wait: 0.02}, succeed]}}]
