"""Models learned from demonstrations (numpy/scipy only; imports nothing else of the project)."""
