# A subtree file included by nodes.yaml: a bare node (a whole tree file with `root:` works too).
sequence:
  name: approach_part
  children:
    - fake_move: {to: [0.5, 0.0, 0.2], duration_s: 0.01}
    - set: {key: approached, value: true}
