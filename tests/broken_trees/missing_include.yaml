# expect: 6:23 file not found: 
name: missing_include
root:
  sequence:
    - succeed: {}
    - include: {file: parts/no_such_part.yaml}
