# expect: 6:34 parameter 'stiffness_N_m' of 'fake_move' = -5 N/m is below the minimum 0 N/m
# expect: 7:25 'attempts' of 'retry' = 0 is below the minimum 1
name: out_of_range
root:
  sequence:
    - fake_move: {stiffness_N_m: -5}
    - retry: {attempts: 0, child: succeed}
