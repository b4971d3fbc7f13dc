# expect: 6:28 unknown field 'atempts' for 'retry' (hint: did you mean 'attempts'?)
# expect: 9:9 unknown parameter 'ofset' for skill 'fake_move' (hint: did you mean 'offset'?)
name: unknown_parameter
root:
  sequence:
    - retry: {attempts: 2, atempts: 3, child: succeed}
    - fake_move:
        to: [0.5, 0.0, 0.2]
        ofset: [0, 0, 0.1]
