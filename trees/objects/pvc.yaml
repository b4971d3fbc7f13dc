description: rigid PVC foam board, 4 mm (the hardest sheet); cut 0.002 m deep
params: {material: pvc, depth_m: 0.002}
blackboard: {entry: [0.41, 0.0, 0.004]}
