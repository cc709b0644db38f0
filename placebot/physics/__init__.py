"""Rigid-body simulation in PyBullet (headless): stability of placements and exact collision
queries on convex parts."""
