description: zucchini held by the gripper for grating (soft flesh, lower break force than carrot)
blackboard:
  # the grating vegetable (trees/grating.yaml; material: sim/tasks/grating/materials.yaml)
  grating_vegetable: {material: zucchini, length_m: 0.22, diameter_m: 0.024}
