"""Cutting physics: vegetable materials and shapes, a fracture-energy cutting model, a MuJoCo adapter."""
