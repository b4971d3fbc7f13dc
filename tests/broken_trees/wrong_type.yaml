# expect: 7:23 'seconds' of 'wait' must be a number, got 'fast'
# expect: 8:23 parameter 'to' of 'fake_move' must be a list of 3 numbers in m, got [0.5, 0.0]
# expect: 9:26 'memory' of 'sequence' must be true or false, got 'maybe'
name: wrong_type
root:
  sequence:
    - wait: {seconds: fast}
    - fake_move: {to: [0.5, 0.0]}
    - sequence: {memory: maybe, children: [succeed]}
