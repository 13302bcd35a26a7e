"""Meshing: the boundary discretised to the metric, MMG2D passes, the moving coast, the
optimiser, the warm remesh and tiling.
"""
