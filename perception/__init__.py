"""Perception: camera model, eye-to-hand calibration, oriented-box detection, cutting points."""
