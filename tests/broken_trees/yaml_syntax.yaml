# expect: 8:1 YAML syntax
name: yaml_syntax
root:
  sequence:
    children:
      - succeed: {}
      - fail: {
