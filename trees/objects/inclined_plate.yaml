description: inclined plate (paper 001 section 5.6, Fig. 12), the paper's P1-P4
blackboard:
  plate: {vertices_m: [[0.36, -0.14, 0.38], [0.37, 0.01, 0.42], [0.50, 0.0, 0.42], [0.50, -0.18, 0.38]]}
