"""Gauges of a mesh: β and γ (eqs 8–10), realised anisotropy, hydrostatic consistency (eq. 4),
the time step, and the run report.
"""
