# expect: 8:29 decision names strategy 'chopp', which is not defined under strategies (hint: did you mean 'chop'?)
name: undefined_strategy
inputs: [target]
root:
  strategy_selector:
    decide:
      on: target.class
      cases: {carrot: [saw, chopp]}
      default: saw
    strategies:
      saw: succeed
      chop: fail
