# A strategy selector: the decision tree ranks strategies from the detected object's class and width;
# when the first strategy fails, the next ranked one gets the next attempt.
name: strategy_fallback
inputs: [target]
root:
  strategy_selector:
    name: cut
    decide:
      on: target.class
      cases:
        carrot: [saw, chop]
        potato:
          on: target.width_m
          threshold: 0.05
          below: [slice, saw]
          above: [saw, slice]
      default: [saw]
    strategies:
      slice:
        fake_cut: {result: success}
      saw:
        sequence:
          - fake_move: {to: target.cut_point, offset: [0, 0, 0.05]}
          - fake_cut: {ticks: 2}
      chop:
        fake_cut: {ticks: 1}
