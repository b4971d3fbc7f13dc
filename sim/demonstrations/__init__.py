"""Synthetic demonstrators: human-like demonstrations generated from the task physics."""
