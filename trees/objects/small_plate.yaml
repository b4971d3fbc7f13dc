description: flat small plate (paper 001 section 5.5, Fig. 10)
blackboard:
  plate: {vertices_m: [[0.38, -0.12, 0.30], [0.38, 0.06, 0.30], [0.54, 0.06, 0.30], [0.54, -0.12, 0.30]]}
