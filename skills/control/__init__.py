"""The shared impedance controller, its reference contract and the robot backend interface."""
