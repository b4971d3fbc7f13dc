# expect: 16:16 monitor has neither abort_if nor succeed_if conditions
# expect: 17:17 synchronise only applies to the policies all and selected
# expect: 18:17 parallel policy 'selected' needs `selected: [child names]`
# expect: 19:17 'children' must be a list of nodes, got 5
# expect: 21:18 initial state 'go' is not defined
# expect: 24:13 state name must be a word, got 'bad name'
# expect: 24:18 node name must be a word (letters, digits, _ - .), got 'bad name'
# expect: 27:17 unknown field 'bogus' for 'succeed'
# expect: 28:7 'wait' is missing required field 'seconds' (duration in s of run time)
# expect: 29:16 include needs a file name, got 3
# Problems reported where a node's body is (or at its type), whether the body is a mapping, a list,
# a scalar or empty.
name: body_locations
root:
  sequence:
    - monitor: {child: {succeed: {}}}
    - parallel: {policy: one, synchronise: true, children: [succeed]}
    - parallel: {policy: selected, children: [succeed]}
    - sequence: 5
    - fsm:
        initial: go
        states:
          bad name:
            do: {succeed: {}}
            transitions: [{on: success, to: done}]
          done: {final: success}
    - succeed: {bogus: 1}
    - wait: {}
    - include: {file: 3}
    - fake_cut: []
    - fake_cut: 5
# expect: 30:17 skill 'fake_cut' needs a mapping of parameters, got []
# expect: 31:17 skill 'fake_cut' needs a mapping of parameters, got 5
