"""Cutting skills' shared parts: the decoupled position/stiffness model (training and reproduction),
the cutting frames taken from a detection, and cut-through recognition from observable signals."""
