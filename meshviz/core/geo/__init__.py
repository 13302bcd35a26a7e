"""Geography: the projection to metres, the projected grid (D, ∇D), the sea and its labelled
boundary, the named regions.
"""
