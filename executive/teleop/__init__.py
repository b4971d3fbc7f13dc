"""Teleoperation (paper 001 section 4.2): input devices, the operator's panel, the teleoperation loop
and the demonstration recorder. Task-agnostic: any tree's scene and controller can be teleoperated."""
