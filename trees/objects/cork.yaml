description: agglomerated cork sheet, 6 mm; cut 0.003 m deep
params: {material: cork, depth_m: 0.003}
blackboard: {entry: [0.41, 0.0, 0.006]}
