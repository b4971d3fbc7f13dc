"""Trained perception models (the vegetable classifier), shipped with the package."""
