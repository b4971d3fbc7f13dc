# expect-object: banana
# expect: 1:1 object file not found for --object banana
name: missing_object
params: {force_limit_N: 60}
root:
  monitor:
    abort_if: [{force_above: params.force_limit_N}]
    child: {wait: 1.0}
