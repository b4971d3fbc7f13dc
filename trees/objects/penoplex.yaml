description: extruded polystyrene foam (penoplex), 20 mm; cut 0.010 m deep
params: {material: penoplex, depth_m: 0.010}
blackboard: {entry: [0.41, 0.0, 0.020]}
