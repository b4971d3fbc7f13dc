description: flat big plate (paper 001 section 5.4, Fig. 8), x 0.34-0.60 m, y -0.17-0.10 m
blackboard:
  plate: {vertices_m: [[0.34, -0.17, 0.30], [0.34, 0.10, 0.30], [0.60, 0.10, 0.30], [0.60, -0.17, 0.30]]}
