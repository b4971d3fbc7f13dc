description: cucumber on the cutting board (class-based strategy order from the tree's decision)
blackboard:
  # the grating vegetable (trees/grating.yaml; material: sim/tasks/grating/materials.yaml)
  grating_vegetable: {material: cucumber, length_m: 0.30, diameter_m: 0.024}
