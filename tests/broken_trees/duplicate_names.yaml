# expect: 7:7 duplicate node name 'step' among the children of 'sequence' (first at line 6)
# expect: 12:11 duplicate key 'a' (first at line 11)
name: duplicate_names
root:
  sequence:
    - succeed: {name: step}
    - fail: {name: step}
    - fsm:
        initial: a
        states:
          a: {final: success}
          a: {final: failure}
