"""What meshviz reads: bathymetry grids (one or several, local surveys), coastlines, domain
files, parameter files, and the checks that catch implausible inputs.
"""
