"""Qt widgets of the explorer: panels, histograms, legends, the map frame, the prisms window.
"""
