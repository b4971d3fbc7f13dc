description: carrot on the cutting board (class-based strategy order from the tree's decision)
blackboard:
  # the grating vegetable (trees/grating.yaml; material: sim/tasks/grating/materials.yaml)
  grating_vegetable: {material: carrot, length_m: 0.18, diameter_m: 0.022}
