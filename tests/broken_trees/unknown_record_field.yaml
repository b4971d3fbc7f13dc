# expect: 13:22 blackboard key 'target.cut_pont' is read here, but the record 'target' written by detect has no field 'cut_pont' (hint: did you mean 'cut_point'?)
# expect: 14:33 blackboard key 'target.clas' is read here, but the record 'target' written by detect has no field 'clas' (hint: did you mean 'class'?)
# A field of a record whose fields the writing skill declares (detect: class, cut_point, ...) is
# checked before the run; records of unknown layout (inputs, `set` values) are not.
name: unknown_record_field
scene: cutting_vegetable
inputs: [hint]
root:
  sequence:
    - detect: {target: any, out: target}
    - set: {key: note, value: {text: hello}}
    - condition: {exists: note.anything}
    - approach: {to: target.cut_pont, offset_along: target.cutting_direction}
    - condition: {equals: {key: target.clas, value: hint.whatever}}
    - approach: {to: target.cut_pose.position_m}
