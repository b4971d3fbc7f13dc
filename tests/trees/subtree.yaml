# One guarded step defined once and used twice with different arguments (as trees/cutting.yaml does
# for its three cutting strategies).
name: subtree
params: {force_limit_N: 60}
subtrees:
  guarded:
    args:
      step: {type: node, doc: the leaf run inside the monitor}
      limit_N: {type: number, default: 60}
    root:
      monitor:
        abort_if: [{force_above: $limit_N}]
        child: $step
root:
  sequence:
    - use: {tree: guarded, name: gentle, args: {step: {fake_cut: {ticks: 3}}, limit_N: 20}}
    - use: {tree: guarded, name: firm, args: {step: {fake_cut: {ticks: 3}}}}
