"""Figures and animations of plans, logs and trajectories (matplotlib)."""
