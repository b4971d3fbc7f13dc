# expect: 6:9 unknown node type 'selctor' (hint: did you mean 'selector'?)
name: unknown_node_type
root:
  sequence:
    children:
      - selctor:
          children: [succeed]
